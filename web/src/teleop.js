// Operator input: keys (W/S, A/D, arrows), an on-screen joystick, a height slider and a
// wheel-mode switch, turned into drive commands. While any input is held the command is
// re-sent at 20 Hz so the server's deadman stays fed; on release one zero command goes
// out and the deadman does the rest.

const SEND_PERIOD_MS = 50;

export class Teleop extends EventTarget {
  constructor({ maxSpeed = 0.3, maxTurn = 0.6 } = {}) {
    super();
    this.maxSpeed = maxSpeed;
    this.maxTurn = maxTurn;
    this.keys = new Set();
    this.stick = { x: 0, y: 0, active: false };
    this.height = 0.1;
    this.mode = 'legged';
    this.timer = null;
  }

  command() {
    let forward = 0;
    let turn = 0;
    if (this.keys.has('w') || this.keys.has('arrowup')) forward += 1;
    if (this.keys.has('s') || this.keys.has('arrowdown')) forward -= 1;
    if (this.keys.has('a') || this.keys.has('arrowleft')) turn += 1;
    if (this.keys.has('d') || this.keys.has('arrowright')) turn -= 1;
    if (this.stick.active) {
      forward = -this.stick.y;
      turn = -this.stick.x;
    }
    return {
      v: +(forward * this.maxSpeed).toFixed(4),
      w: +(turn * this.maxTurn).toFixed(4),
      h: this.height,
      mode: this.mode,
    };
  }

  active() {
    return this.keys.size > 0 || this.stick.active;
  }

  emit() {
    this.dispatchEvent(new CustomEvent('drive', { detail: this.command() }));
  }

  update() {
    if (this.active() && !this.timer) {
      this.emit();
      this.timer = setInterval(() => this.emit(), SEND_PERIOD_MS);
    } else if (!this.active() && this.timer) {
      clearInterval(this.timer);
      this.timer = null;
      this.emit();
    } else if (this.active()) {
      this.emit();
    }
  }

  emergencyStop() {
    this.keys.clear();
    this.stick = { x: 0, y: 0, active: false };
    if (this.timer) clearInterval(this.timer);
    this.timer = null;
    this.dispatchEvent(new Event('estop'));
  }

  attachKeys(target) {
    const driveKeys = new Set(['w', 'a', 's', 'd', 'arrowup', 'arrowdown', 'arrowleft', 'arrowright']);
    target.addEventListener('keydown', (e) => {
      if (e.target && ['INPUT', 'SELECT', 'TEXTAREA'].includes(e.target.tagName)) return;
      const key = e.key.toLowerCase();
      if (key === ' ') {
        e.preventDefault();
        this.emergencyStop();
        return;
      }
      if (!driveKeys.has(key)) return;
      e.preventDefault();
      if (!this.keys.has(key)) {
        this.keys.add(key);
        this.update();
      }
    });
    target.addEventListener('keyup', (e) => {
      const key = e.key.toLowerCase();
      if (this.keys.delete(key)) this.update();
    });
    window.addEventListener('blur', () => {
      if (this.keys.size) {
        this.keys.clear();
        this.update();
      }
    });
  }

  attachJoystick(pad, knob) {
    const move = (e) => {
      const r = pad.getBoundingClientRect();
      const half = r.width / 2;
      let x = (e.clientX - r.left - half) / half;
      let y = (e.clientY - r.top - half) / half;
      const n = Math.hypot(x, y);
      if (n > 1) {
        x /= n;
        y /= n;
      }
      this.stick = { x, y, active: true };
      knob.style.transform = `translate(${x * half * 0.7}px, ${y * half * 0.7}px)`;
      this.update();
    };
    pad.addEventListener('pointerdown', (e) => {
      pad.setPointerCapture(e.pointerId);
      move(e);
    });
    pad.addEventListener('pointermove', (e) => {
      if (this.stick.active) move(e);
    });
    const release = () => {
      this.stick = { x: 0, y: 0, active: false };
      knob.style.transform = '';
      this.update();
    };
    pad.addEventListener('pointerup', release);
    pad.addEventListener('pointercancel', release);
  }

  setHeight(h) {
    this.height = h;
    this.emit();
  }

  setMode(mode) {
    this.mode = mode;
    this.emit();
  }
}
