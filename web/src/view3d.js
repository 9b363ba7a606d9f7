// The 3D view: terrain, obstacles and the robot's parts as `get scene` describes them,
// posed from `state` frames and interpolated at the display's frame rate. World frame
// z up, x forward at start, as in the simulator.

import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { mergeGeometries } from 'three/examples/jsm/utils/BufferGeometryUtils.js';

const PATH_POINTS = 20000;

// The lights. The sun keeps its direction: it follows the robot at this offset.
const SUN_OFFSET_M = new THREE.Vector3(-2, -3, 6);
const SUN_INTENSITY = 2.2;
const SKY_COLOUR = new THREE.Color(0xffffff);
const GROUND_COLOUR = new THREE.Color(0x806040);
const HEMISPHERE_INTENSITY = 1.0;

// True when WebGL runs in software (SwiftShader, llvmpipe): there every pixel, sample and
// shadow-map texel costs CPU time, and the page falls back to the low quality settings.
export function softwareWebGL() {
  const probe = document.createElement('canvas');
  const gl = probe.getContext('webgl2') ?? probe.getContext('webgl');
  if (!gl) return true;
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  const name = String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
  gl.getExtension('WEBGL_lose_context')?.loseContext();
  return /swiftshader|llvmpipe|softpipe|software/i.test(name);
}

// Render settings. quality 'high': antialiasing, shadows, physically based shading, pixel
// ratio up to 2, full tessellation; 'low': none of those (Lambert shading, coarser shapes,
// heightfields under 12000 triangles, the static world's lighting baked into its vertex
// colours), pixel ratio 1; 'auto' (default): low
// on software WebGL, else high. `overrides` (aa, shadows, lambert, coarse, dpr,
// terrainTriangles, adaptive, baked; from the page's URL) change single settings, for
// profiling.
export function renderSettings(quality = 'auto', overrides = {}) {
  const low = quality === 'low' || (quality !== 'high' && softwareWebGL());
  const settings = {
    quality: low ? 'low' : 'high',
    antialias: !low,
    shadows: !low,
    pixelRatio: low ? 1 : Math.min(window.devicePixelRatio, 2),
    lambert: low, // Lambert shading instead of the physically based one
    coarse: low, // fewer triangles per capsule, cylinder and sphere
    maxTerrainTriangles: low ? 12000 : Infinity, // heightfields drawn every 2nd, 3rd... sample past it
    // The ground fills most of the view: the static world (terrain, ground, obstacles) lit
    // once per vertex and drawn unlit costs a fraction of Lambert's per-pixel lighting.
    bakedWorld: low,
    // Software WebGL is fill-rate bound: lower the drawing-buffer resolution (down to half)
    // while frames take longer than a 60 Hz display allows. It rises again only when frames
    // come in under 13 ms, which a 60 Hz display never shows (its frames are 16.7 ms however
    // fast they are drawn): there the buffer stays at the size that fitted.
    adaptiveResolution: low,
  };
  if (overrides.aa !== undefined) settings.antialias = overrides.aa;
  if (overrides.lambert !== undefined) settings.lambert = overrides.lambert;
  if (overrides.shadows !== undefined) settings.shadows = overrides.shadows;
  if (overrides.dpr !== undefined) settings.pixelRatio = overrides.dpr;
  if (overrides.coarse !== undefined) settings.coarse = overrides.coarse;
  if (overrides.terrainTriangles !== undefined) settings.maxTerrainTriangles = overrides.terrainTriangles;
  if (overrides.adaptive !== undefined) settings.adaptiveResolution = overrides.adaptive;
  if (overrides.baked !== undefined) settings.bakedWorld = overrides.baked;
  return settings;
}

// Tessellation: `coarse` for software WebGL, where every triangle costs (20 arcs of 3
// capsules each are most of the robot's triangles; a 6-sided capsule of 36 triangles still
// reads as round at the size an arc is drawn).
function geometryFor(shape, coarse = false) {
  let geometry;
  switch (shape.shape) {
    case 'box':
      geometry = new THREE.BoxGeometry(...shape.size_m);
      break;
    case 'sphere':
      geometry = new THREE.SphereGeometry(shape.radius_m, coarse ? 12 : 24, coarse ? 8 : 16);
      break;
    case 'cylinder': {
      // three's cylinders run along y; the simulator's along z.
      geometry = new THREE.CylinderGeometry(shape.radius_m, shape.radius_m, shape.length_m, coarse ? 12 : 32);
      geometry.rotateX(Math.PI / 2);
      break;
    }
    case 'capsule': {
      geometry = new THREE.CapsuleGeometry(shape.radius_m, shape.length_m, coarse ? 1 : 6, coarse ? 6 : 12);
      geometry.rotateX(Math.PI / 2);
      break;
    }
    case 'mesh': {
      geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.Float32BufferAttribute(shape.vertices_m, 3));
      geometry.setIndex(shape.triangles);
      geometry.computeVertexNormals();
      break;
    }
    default:
      return null;
  }
  return geometry;
}

function meshFor(shape, material) {
  const geometry = geometryFor(shape);
  if (!geometry) return null;
  const mesh = new THREE.Mesh(geometry, material);
  mesh.castShadow = true;
  mesh.receiveShadow = true;
  return mesh;
}

// One geometry for all the shapes of a part, in the part's frame (null when none is drawable).
function partGeometry(shapes, coarse) {
  const pieces = [];
  const matrix = new THREE.Matrix4();
  for (const shape of shapes) {
    const g = geometryFor(shape, coarse);
    if (!g) continue;
    const p = shape.p ?? [0, 0, 0];
    const q = shape.q ?? [1, 0, 0, 0];
    matrix.compose(new THREE.Vector3(p[0], p[1], p[2]), new THREE.Quaternion(q[1], q[2], q[3], q[0]), new THREE.Vector3(1, 1, 1));
    g.applyMatrix4(matrix);
    // mergeGeometries needs the same attributes everywhere: positions and normals only.
    for (const name of Object.keys(g.attributes)) if (name !== 'position' && name !== 'normal') g.deleteAttribute(name);
    pieces.push(g); // every shape's geometry is indexed, as mergeGeometries needs
  }
  if (pieces.length === 0) return null;
  return pieces.length === 1 ? pieces[0] : mergeGeometries(pieces, false);
}

function applyPose(object, p, q) {
  if (p) object.position.set(p[0], p[1], p[2]);
  if (q) object.quaternion.set(q[1], q[2], q[3], q[0]); // wire order is w, x, y, z
}

// A static mesh's geometry in the world frame with its lighting baked into the vertex
// colours, to be drawn unlit: lit as the scene's Lambert materials would light it by the
// sun and the hemisphere light (three's physically based units: irradiance times albedo
// over pi, in linear colour). Flat-shaded meshes get one normal per face. Attributes:
// position and colour. The mesh's own geometry is disposed.
function bakedGeometry(mesh) {
  let geometry = mesh.geometry.clone();
  mesh.geometry.dispose();
  if (mesh.material.flatShading) {
    if (geometry.index) geometry = geometry.toNonIndexed();
    geometry.computeVertexNormals(); // unindexed: the face normal at each corner
  }
  const count = geometry.attributes.position.count;
  if (!geometry.attributes.color) geometry.setAttribute('color', new THREE.BufferAttribute(new Float32Array(3 * count).fill(1), 3));
  const normals = geometry.attributes.normal;
  const colours = geometry.attributes.color;
  const albedo = mesh.material.color;
  const sun = SUN_OFFSET_M.clone().normalize();
  const n = new THREE.Vector3();
  const hemi = new THREE.Color();
  for (let k = 0; k < count; k++) {
    n.fromBufferAttribute(normals, k).applyQuaternion(mesh.quaternion);
    const direct = SUN_INTENSITY * Math.max(0, n.dot(sun));
    hemi.copy(GROUND_COLOUR).lerp(SKY_COLOUR, 0.5 * n.z + 0.5).multiplyScalar(HEMISPHERE_INTENSITY);
    colours.setXYZ(
      k,
      (albedo.r * colours.getX(k) * (direct + hemi.r)) / Math.PI,
      (albedo.g * colours.getY(k) * (direct + hemi.g)) / Math.PI,
      (albedo.b * colours.getZ(k) * (direct + hemi.b)) / Math.PI,
    );
  }
  mesh.updateMatrix();
  geometry.applyMatrix4(mesh.matrix);
  for (const name of Object.keys(geometry.attributes)) if (name !== 'position' && name !== 'color') geometry.deleteAttribute(name);
  return geometry;
}

// The terrain drawn every `stride` samples (1: all), so that it stays under maxTriangles.
function heightfieldMesh(t, material, maxTriangles = Infinity) {
  const [sx, sy] = t.samples;
  let stride = 1;
  while (2 * Math.ceil((sx - 1) / stride) * Math.ceil((sy - 1) / stride) > maxTriangles) stride++;
  const nx = Math.floor((sx - 1) / stride) + 1;
  const ny = Math.floor((sy - 1) / stride) + 1;
  const dx = t.spacing_m[0] * stride;
  const dy = t.spacing_m[1] * stride;
  const heights = new Float64Array(nx * ny);
  for (let j = 0; j < ny; j++) {
    for (let i = 0; i < nx; i++) heights[j * nx + i] = t.heights_m[j * stride * sx + i * stride];
  }
  const positions = new Float32Array(nx * ny * 3);
  const colours = new Float32Array(nx * ny * 3);
  let zmin = Infinity;
  let zmax = -Infinity;
  for (const z of heights) {
    zmin = Math.min(zmin, z);
    zmax = Math.max(zmax, z);
  }
  const span = Math.max(zmax - zmin, 1e-6);
  const low = new THREE.Color('#6b5b3e');
  const high = new THREE.Color('#a9c47f');
  const c = new THREE.Color();
  for (let j = 0; j < ny; j++) {
    for (let i = 0; i < nx; i++) {
      const k = j * nx + i;
      const z = heights[k];
      positions.set([t.origin_m[0] + i * dx, t.origin_m[1] + j * dy, z], 3 * k);
      c.copy(low).lerp(high, (z - zmin) / span);
      colours.set([c.r, c.g, c.b], 3 * k);
    }
  }
  const index = [];
  for (let j = 0; j + 1 < ny; j++) {
    for (let i = 0; i + 1 < nx; i++) {
      const a = j * nx + i;
      index.push(a, a + 1, a + nx, a + 1, a + nx + 1, a + nx);
    }
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  geometry.setAttribute('color', new THREE.BufferAttribute(colours, 3));
  geometry.setIndex(index);
  geometry.computeVertexNormals();
  material.vertexColors = true;
  const mesh = new THREE.Mesh(geometry, material);
  mesh.receiveShadow = true;
  return mesh;
}

export class View3D {
  // settings: see renderSettings().
  constructor(canvas, settings = renderSettings()) {
    this.canvas = canvas;
    this.settings = settings;
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: settings.antialias, powerPreference: 'high-performance' });
    this.renderer.setPixelRatio(settings.pixelRatio);
    this.renderer.shadowMap.enabled = settings.shadows;
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color('#dfe8ef');
    this.camera = new THREE.PerspectiveCamera(50, 1, 0.01, 200);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(-1.2, -1.2, 0.8);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.target.set(0, 0, 0.1);
    this.controls.enableDamping = true;

    const sun = new THREE.DirectionalLight(0xffffff, SUN_INTENSITY);
    sun.position.copy(SUN_OFFSET_M);
    sun.castShadow = settings.shadows;
    sun.shadow.mapSize.set(2048, 2048);
    for (const k of ['left', 'bottom']) sun.shadow.camera[k] = -4;
    for (const k of ['right', 'top']) sun.shadow.camera[k] = 4;
    this.sun = sun;
    const hemisphere = new THREE.HemisphereLight(SKY_COLOUR, GROUND_COLOUR, HEMISPHERE_INTENSITY);
    hemisphere.position.set(0, 0, 1); // the sky is up: +z here, not three's default +y
    this.scene.add(sun, sun.target, hemisphere);

    this.world = new THREE.Group();
    this.robot = new THREE.Group();
    this.scene.add(this.world, this.robot);
    this.parts = [];
    this.instanced = [];
    this.previous = null;
    this.latest = null;
    this.follow = true;

    const pathGeometry = new THREE.BufferGeometry();
    pathGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(PATH_POINTS * 3), 3));
    pathGeometry.setDrawRange(0, 0);
    this.path = new THREE.Line(pathGeometry, new THREE.LineBasicMaterial({ color: '#d62828' }));
    this.pathCount = 0;
    this.scene.add(this.path);
  }

  // A physically based material, or (settings.lambert) a Lambert one of the same colour.
  material({ metalness, roughness, ...options }) {
    if (this.settings.lambert) return new THREE.MeshLambertMaterial(options);
    return new THREE.MeshStandardMaterial({ metalness, roughness, ...options });
  }

  clearGroup(group) {
    for (const child of [...group.children]) {
      group.remove(child);
      child.traverse((o) => {
        if (o.geometry) o.geometry.dispose();
        if (o.material) o.material.dispose(); // setScene makes new ones
        if (o.isInstancedMesh) o.dispose();
      });
    }
  }

  setScene(description) {
    this.clearGroup(this.world);
    this.clearGroup(this.robot);
    this.parts = [];
    this.resetPath();
    const material = (options) => this.material(options);
    const ground = material({ color: '#9aa66f', roughness: 0.95 });
    const terrain = description.terrain ?? { kind: 'plane' };
    this.sceneName = description.name;
    if (terrain.kind === 'heightfield') {
      this.world.add(heightfieldMesh(terrain, ground, this.settings.maxTerrainTriangles));
    } else {
      const plane = new THREE.Mesh(new THREE.PlaneGeometry(60, 60), ground);
      plane.receiveShadow = true;
      this.world.add(plane);
      const grid = new THREE.GridHelper(60, 120, 0x666666, 0x999999);
      grid.rotateX(Math.PI / 2);
      grid.position.z = 0.001;
      this.world.add(grid);
    }
    const rock = material({ color: '#8c8c8c', roughness: 0.8, flatShading: true });
    for (const o of description.obstacles ?? []) {
      const mesh = meshFor(o, rock);
      if (!mesh) continue;
      applyPose(mesh, o.p, o.q);
      mesh.userData.id = o.id;
      this.world.add(mesh);
    }
    if (this.settings.bakedWorld) {
      // Unlit, the static world needs one material: one draw call for the indexed geometry
      // and one for the unindexed (flat-shaded) one, however many obstacles there are.
      const meshes = this.world.children.filter((o) => o.isMesh);
      const geometries = meshes.map(bakedGeometry);
      for (const mesh of meshes) this.world.remove(mesh);
      for (const indexed of [true, false]) {
        const pieces = geometries.filter((g) => (g.index !== null) === indexed);
        if (pieces.length === 0) continue;
        const merged = pieces.length === 1 ? pieces[0] : mergeGeometries(pieces, false);
        if (pieces.length > 1) for (const g of pieces) g.dispose();
        this.world.add(new THREE.Mesh(merged, new THREE.MeshBasicMaterial({ vertexColors: true })));
      }
      ground.dispose();
      rock.dispose();
    }
    const materials = {
      chassis: material({ color: '#30343f', metalness: 0.3, roughness: 0.5 }),
      hub: material({ color: '#c0c0c0', metalness: 0.6, roughness: 0.4 }),
      arc: material({ color: '#f2a541', roughness: 0.6 }),
      link: material({ color: '#555555' }),
    };
    // Parts with the same shapes (the 20 arcs, the hubs) share one geometry and are drawn as
    // one InstancedMesh: a handful of draw calls for the robot instead of one per shape.
    // this.parts keeps one pose holder (an Object3D, not in the scene) per part, in the order
    // of the state frames' parts.
    const batches = new Map();
    for (const part of description.parts ?? []) {
      const kind = part.kind === 'chassis' ? 'chassis' : part.kind === 'arc' ? 'arc' : 'hub';
      const key = `${kind} ${JSON.stringify(part.shapes ?? [])}`;
      if (!batches.has(key)) batches.set(key, { kind, shapes: part.shapes ?? [], holders: [] });
      const holder = new THREE.Object3D();
      holder.name = part.name;
      batches.get(key).holders.push(holder);
      this.parts.push(holder);
    }
    this.instanced = [];
    for (const batch of batches.values()) {
      const geometry = partGeometry(batch.shapes, this.settings.coarse);
      if (!geometry) continue;
      const mesh = new THREE.InstancedMesh(geometry, materials[batch.kind], batch.holders.length);
      mesh.castShadow = true;
      mesh.receiveShadow = true;
      mesh.frustumCulled = false; // the instances move; the robot is in view anyway
      mesh.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
      batch.holders.forEach((holder, i) => mesh.setMatrixAt(i, holder.matrix));
      this.robot.add(mesh);
      this.instanced.push({ mesh, holders: batch.holders });
    }
  }

  // Copies the parts' poses into the instance matrices.
  updateInstances() {
    for (const { mesh, holders } of this.instanced) {
      for (let i = 0; i < holders.length; i++) {
        holders[i].updateMatrix();
        mesh.setMatrixAt(i, holders[i].matrix);
      }
      mesh.instanceMatrix.needsUpdate = true;
    }
  }

  resetPath() {
    this.pathCount = 0;
    this.path.geometry.setDrawRange(0, 0);
  }

  // poses: array of [x, y, z, qw, qx, qy, qz], one per part of the scene's robot.
  // groundZ: height of the ground under the chassis, for drawing the path on it.
  pushState(t, poses, chassisP, groundZ) {
    this.previous = this.latest;
    this.latest = { t, poses, received: performance.now() };
    if (chassisP && this.pathCount < PATH_POINTS) {
      const last = this.pathCount > 0 ? this.path.geometry.attributes.position.array.subarray(3 * (this.pathCount - 1), 3 * this.pathCount) : null;
      if (!last || Math.hypot(chassisP[0] - last[0], chassisP[1] - last[1]) > 0.01) {
        const positions = this.path.geometry.attributes.position;
        positions.array.set([chassisP[0], chassisP[1], groundZ + 0.004], 3 * this.pathCount);
        positions.addUpdateRange(3 * this.pathCount, 3); // upload the new point, not the whole buffer
        positions.needsUpdate = true;
        this.pathCount++;
        this.path.geometry.setDrawRange(0, this.pathCount);
      }
    }
  }

  // Interpolates between the two latest states so motion is smooth at any frame rate.
  pose(now) {
    if (!this.latest) return;
    const a = this.previous;
    const b = this.latest;
    let s = 1;
    if (a && b.t > a.t) {
      const periodMs = Math.max((b.t - a.t) * 1000, 1);
      s = Math.min((now - b.received) / periodMs, 1);
    }
    const qa = new THREE.Quaternion();
    const qb = new THREE.Quaternion();
    for (let i = 0; i < this.parts.length && i < b.poses.length; i++) {
      const pb = b.poses[i];
      const pa = a && a.poses[i] ? a.poses[i] : pb;
      // Interpolate from the previous state towards the latest one.
      const mix = s;
      this.parts[i].position.set(
        pa[0] + (pb[0] - pa[0]) * mix,
        pa[1] + (pb[1] - pa[1]) * mix,
        pa[2] + (pb[2] - pa[2]) * mix,
      );
      qa.set(pa[4], pa[5], pa[6], pa[3]);
      qb.set(pb[4], pb[5], pb[6], pb[3]);
      this.parts[i].quaternion.slerpQuaternions(qa, qb, mix);
    }
  }

  // Frame-time feedback on the drawing-buffer scale (see renderSettings). Decides at most
  // twice a second from the mean frame interval, so the buffer is not reallocated often.
  adaptResolution(now) {
    if (!this.settings.adaptiveResolution) return;
    const a = this.adaptive ?? (this.adaptive = { scale: this.settings.pixelRatio, since: now, frames: 0 });
    a.frames++;
    const elapsed = now - a.since;
    if (elapsed < 500) return;
    const frameMs = elapsed / a.frames;
    a.since = now;
    a.frames = 0;
    const minScale = 0.5 * this.settings.pixelRatio;
    let scale = a.scale;
    if (frameMs > 18) scale = Math.max(minScale, scale * Math.sqrt(16.7 / frameMs));
    else if (frameMs < 13) scale = Math.min(this.settings.pixelRatio, scale * 1.1);
    if (Math.abs(scale - a.scale) < 0.02) return;
    a.scale = scale;
    this.renderer.setPixelRatio(scale);
    this.resize();
  }

  render(now) {
    this.adaptResolution(now);
    this.pose(now);
    this.updateInstances();
    if (this.follow && this.parts.length) {
      const chassis = this.parts[0].position;
      const delta = new THREE.Vector3().subVectors(chassis, this.controls.target);
      this.controls.target.add(delta);
      this.camera.position.add(delta);
      this.sun.position.copy(chassis).add(SUN_OFFSET_M);
      this.sun.target.position.copy(chassis);
    }
    this.controls.update();
    this.renderer.render(this.scene, this.camera);
  }

  resize() {
    const w = this.canvas.clientWidth;
    const h = this.canvas.clientHeight;
    if (w === 0 || h === 0) return;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }
}
