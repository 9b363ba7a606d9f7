// WebSocket client for the wheg.v1 protocol: request/reply by id, stream frames by op,
// and automatic reconnection with back-off. It knows nothing of the page.

const PROTOCOL = 'wheg.v1';

export class Connection extends EventTarget {
  // `url`: the websocket's URL, or a function giving it at each (re)connection.
  constructor(url) {
    super();
    this.url = url;
    this.socket = null;
    this.nextId = 1;
    this.pending = new Map();
    this.streamHandlers = new Map();
    this.retryMs = 250;
    this.state = 'connecting';
    this.closedByUser = false;
  }

  open() {
    clearTimeout(this.retryTimer);
    this.closedByUser = false;
    this.setState('connecting');
    const socket = new WebSocket(typeof this.url === 'function' ? this.url() : this.url, PROTOCOL);
    this.socket = socket;
    socket.onopen = () => {
      this.retryMs = 250;
      this.setState('open');
      this.dispatchEvent(new Event('open'));
    };
    socket.onmessage = (event) => this.receive(event.data);
    socket.onclose = () => {
      if (this.socket !== socket) return;
      this.socket = null;
      for (const { reject } of this.pending.values()) reject(new Error('connection closed'));
      this.pending.clear();
      this.setState('closed');
      this.dispatchEvent(new Event('close'));
      if (!this.closedByUser) {
        this.retryTimer = setTimeout(() => this.open(), this.retryMs);
        this.retryMs = Math.min(this.retryMs * 2, 4000);
      }
    };
    socket.onerror = () => socket.close();
  }

  close() {
    this.closedByUser = true;
    clearTimeout(this.retryTimer);
    if (this.socket) this.socket.close();
  }

  setState(state) {
    this.state = state;
    this.dispatchEvent(new CustomEvent('state', { detail: state }));
  }

  // Sends a request and resolves with its result, or rejects with the error object.
  request(op, fields = {}, timeoutMs = 5000) {
    if (!this.socket || this.socket.readyState !== WebSocket.OPEN) {
      return Promise.reject({ code: 'not_connected', message: 'not connected to the server' });
    }
    const id = this.nextId++;
    this.socket.send(JSON.stringify({ op, id, ...fields }));
    return new Promise((resolve, reject) => {
      const timer = setTimeout(() => {
        this.pending.delete(id);
        reject({ code: 'timeout', message: `no reply to ${op} within ${timeoutMs} ms` });
      }, timeoutMs);
      this.pending.set(id, {
        resolve: (v) => { clearTimeout(timer); resolve(v); },
        reject: (e) => { clearTimeout(timer); reject(e); },
      });
    });
  }

  // Fire-and-forget (used for the drive stream, where only the latest value matters).
  send(op, fields = {}) {
    if (!this.socket || this.socket.readyState !== WebSocket.OPEN) return false;
    this.socket.send(JSON.stringify({ op, ...fields }));
    return true;
  }

  onStream(op, handler) {
    this.streamHandlers.set(op, handler);
  }

  receive(text) {
    let message;
    try {
      message = JSON.parse(text);
    } catch {
      return;
    }
    if (message.id !== undefined && this.pending.has(message.id)) {
      const { resolve, reject } = this.pending.get(message.id);
      this.pending.delete(message.id);
      if (message.ok) resolve(message.result ?? {});
      else {
        reject(message.error ?? { message: 'request failed' });
        this.dispatchEvent(new CustomEvent('error-reply', { detail: message.error }));
      }
      return;
    }
    if (message.ok === false && message.error) {
      this.dispatchEvent(new CustomEvent('error-reply', { detail: message.error }));
      return;
    }
    const handler = this.streamHandlers.get(message.op);
    if (handler) handler(message);
  }
}
