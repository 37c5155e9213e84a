"use strict";
// The replay viewer: unpacks the embedded arrays (see the Rust module
// `taskstack::replay`) and draws each frame with WebGL 2.

const errorBox = document.getElementById("error");
function fail(e) {
  console.error(e);
  errorBox.textContent = String(e && e.stack ? e.stack : e);
}

// ---- data ---------------------------------------------------------------

async function unpack(meta, name) {
  const info = meta.blobs[name];
  if (!info) return null;
  const text = document.getElementById("blob-" + name).textContent.trim();
  const bin = atob(text);
  const packed = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) packed[i] = bin.charCodeAt(i);
  const stream = new Blob([packed]).stream().pipeThrough(new DecompressionStream("deflate"));
  let bytes = new Uint8Array(await new Response(stream).arrayBuffer());
  const size = { f64: 8, f32: 4, u16: 2 }[info.type];
  const n = bytes.length / size;
  if (info.filter !== "plain") {
    const raw = new Uint8Array(bytes.length);
    for (let k = 0; k < size; k++) {
      const off = k * n;
      for (let i = 0; i < n; i++) raw[i * size + k] = bytes[off + i];
    }
    bytes = raw;
  }
  const view = new DataView(bytes.buffer);
  let out;
  if (info.type === "f64") {
    out = new Float64Array(n);
    for (let i = 0; i < n; i++) out[i] = view.getFloat64(8 * i, true);
  } else if (info.type === "f32") {
    out = new Float32Array(n);
    for (let i = 0; i < n; i++) out[i] = view.getFloat32(4 * i, true);
  } else {
    out = new Uint16Array(n);
    for (let i = 0; i < n; i++) out[i] = view.getUint16(2 * i, true);
    if (info.filter === "delta-planes") for (let i = 1; i < n; i++) out[i] = (out[i] + out[i - 1]) & 0xffff;
  }
  return out;
}

// ---- small maths (column-major 4×4 matrices as plain arrays) -------------

function quatMat(x, y, z, w, qx, qy, qz) {
  // [qw qx qy qz] and translation → column-major 4×4.
  const n = Math.hypot(w, qx, qy, qz) || 1;
  w /= n; qx /= n; qy /= n; qz /= n;
  return [
    1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy + w * qz), 2 * (qx * qz - w * qy), 0,
    2 * (qx * qy - w * qz), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz + w * qx), 0,
    2 * (qx * qz + w * qy), 2 * (qy * qz - w * qx), 1 - 2 * (qx * qx + qy * qy), 0,
    x, y, z, 1,
  ];
}
function mul(a, b) {
  const o = new Array(16);
  for (let c = 0; c < 4; c++)
    for (let r = 0; r < 4; r++)
      o[c * 4 + r] = a[r] * b[c * 4] + a[4 + r] * b[c * 4 + 1] + a[8 + r] * b[c * 4 + 2] + a[12 + r] * b[c * 4 + 3];
  return o;
}
function apply(m, p) {
  return [m[0] * p[0] + m[4] * p[1] + m[8] * p[2] + m[12], m[1] * p[0] + m[5] * p[1] + m[9] * p[2] + m[13], m[2] * p[0] + m[6] * p[1] + m[10] * p[2] + m[14]];
}
function rotate(m, v) {
  return [m[0] * v[0] + m[4] * v[1] + m[8] * v[2], m[1] * v[0] + m[5] * v[1] + m[9] * v[2], m[2] * v[0] + m[6] * v[1] + m[10] * v[2]];
}
function normalize(v) {
  const n = Math.hypot(v[0], v[1], v[2]) || 1;
  return [v[0] / n, v[1] / n, v[2] / n];
}
function cross(a, b) {
  return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
}
// A frame at p whose z axis is along `axis`.
function alongZ(p, axis) {
  const z = normalize(axis);
  const helper = Math.abs(z[2]) < 0.9 ? [0, 0, 1] : [1, 0, 0];
  const x = normalize(cross(helper, z));
  const y = cross(z, x);
  return [x[0], x[1], x[2], 0, y[0], y[1], y[2], 0, z[0], z[1], z[2], 0, p[0], p[1], p[2], 1];
}
function perspective(fovy, aspect, near, far) {
  const f = 1 / Math.tan(fovy / 2), nf = 1 / (near - far);
  return [f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) * nf, -1, 0, 0, 2 * far * near * nf, 0];
}
function lookAt(eye, target, up) {
  const z = normalize([eye[0] - target[0], eye[1] - target[1], eye[2] - target[2]]);
  const x = normalize(cross(up, z));
  const y = cross(z, x);
  const d = (a) => -(a[0] * eye[0] + a[1] * eye[1] + a[2] * eye[2]);
  return [x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0, d(x), d(y), d(z), 1];
}

// ---- meshes --------------------------------------------------------------

function boxMesh() {
  const pos = [], nor = [], end = [], idx = [];
  const faces = [
    [[1, 0, 0], [0, 1, 0], [0, 0, 1]], [[-1, 0, 0], [0, 0, 1], [0, 1, 0]],
    [[0, 1, 0], [0, 0, 1], [1, 0, 0]], [[0, -1, 0], [1, 0, 0], [0, 0, 1]],
    [[0, 0, 1], [1, 0, 0], [0, 1, 0]], [[0, 0, -1], [0, 1, 0], [1, 0, 0]],
  ];
  for (const [n, u, v] of faces) {
    const base = pos.length / 3;
    for (const [a, b] of [[-1, -1], [1, -1], [1, 1], [-1, 1]]) {
      pos.push(n[0] + a * u[0] + b * v[0], n[1] + a * u[1] + b * v[1], n[2] + a * u[2] + b * v[2]);
      nor.push(...n);
      end.push(0);
    }
    idx.push(base, base + 1, base + 2, base, base + 2, base + 3);
  }
  return { pos, nor, end, idx };
}

// A unit sphere split at its equator: the upper half is moved to the
// capsule's far end by the shader (attribute `end`), so the band between
// the two equator rings is the capsule's cylinder.
function capsuleMesh(segments, rings) {
  const pos = [], nor = [], end = [], idx = [];
  const lats = [];
  for (let i = 0; i <= rings; i++) lats.push([Math.PI / 2 - (i * Math.PI) / 2 / rings, 1]);
  for (let i = 0; i <= rings; i++) lats.push([(-i * Math.PI) / 2 / rings, 0]);
  for (const [lat, e] of lats)
    for (let j = 0; j <= segments; j++) {
      const lon = (j * 2 * Math.PI) / segments;
      const v = [Math.cos(lat) * Math.cos(lon), Math.cos(lat) * Math.sin(lon), Math.sin(lat)];
      pos.push(...v); nor.push(...v); end.push(e);
    }
  const row = segments + 1;
  for (let i = 0; i + 1 < lats.length; i++)
    for (let j = 0; j < segments; j++) {
      const a = i * row + j, b = a + row;
      idx.push(a, b, a + 1, a + 1, b, b + 1);
    }
  return { pos, nor, end, idx };
}

// ---- WebGL ---------------------------------------------------------------

const MESH_VS = `#version 300 es
in vec3 aPos; in vec3 aNormal; in float aEnd;
uniform mat4 uViewProj, uModel; uniform vec3 uScale; uniform float uLength;
out vec3 vNormal; out vec3 vWorld;
void main() {
  vec3 p = aPos * uScale + vec3(0.0, 0.0, aEnd * uLength);
  vec4 w = uModel * vec4(p, 1.0);
  vWorld = w.xyz;
  vNormal = mat3(uModel) * aNormal;
  gl_Position = uViewProj * w;
}`;
const MESH_FS = `#version 300 es
precision highp float;
in vec3 vNormal; in vec3 vWorld; uniform vec4 uColor; uniform vec3 uEye;
out vec4 outColor;
void main() {
  vec3 n = normalize(vNormal);
  vec3 l = normalize(vec3(0.4, 0.3, 1.0));
  float diffuse = max(dot(n, l), 0.0);
  float sky = 0.5 + 0.5 * n.z;
  vec3 v = normalize(uEye - vWorld);
  float spec = pow(max(dot(reflect(-l, n), v), 0.0), 24.0) * 0.25;
  vec3 c = uColor.rgb * (0.42 + 0.22 * sky + 0.5 * diffuse) + vec3(spec);
  outColor = vec4(c, uColor.a);
}`;
const LINE_VS = `#version 300 es
in vec3 aPos; in vec4 aColor; uniform mat4 uViewProj; uniform float uPointSize;
out vec4 vColor;
void main() { vColor = aColor; gl_Position = uViewProj * vec4(aPos, 1.0); gl_PointSize = uPointSize; }`;
const LINE_FS = `#version 300 es
precision highp float; in vec4 vColor; out vec4 outColor;
void main() { outColor = vColor; }`;

function program(gl, vs, fs) {
  const p = gl.createProgram();
  for (const [type, src] of [[gl.VERTEX_SHADER, vs], [gl.FRAGMENT_SHADER, fs]]) {
    const s = gl.createShader(type);
    gl.shaderSource(s, src);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
    gl.attachShader(p, s);
  }
  gl.linkProgram(p);
  if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
  const u = {};
  const count = gl.getProgramParameter(p, gl.ACTIVE_UNIFORMS);
  for (let i = 0; i < count; i++) {
    const name = gl.getActiveUniform(p, i).name;
    u[name] = gl.getUniformLocation(p, name);
  }
  return { p, u };
}

function meshVao(gl, prog, mesh) {
  const vao = gl.createVertexArray();
  gl.bindVertexArray(vao);
  for (const [name, data, size] of [["aPos", mesh.pos, 3], ["aNormal", mesh.nor, 3], ["aEnd", mesh.end, 1]]) {
    const loc = gl.getAttribLocation(prog.p, name);
    const buf = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, buf);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(data), gl.STATIC_DRAW);
    if (loc >= 0) {
      gl.enableVertexAttribArray(loc);
      gl.vertexAttribPointer(loc, size, gl.FLOAT, false, 0, 0);
    }
  }
  const ib = gl.createBuffer();
  gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ib);
  gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, new Uint16Array(mesh.idx), gl.STATIC_DRAW);
  gl.bindVertexArray(null);
  return { vao, count: mesh.idx.length };
}

// A line (or point) buffer of interleaved [x y z r g b a] vertices.
function lineBuffer(gl, prog, capacity) {
  const vao = gl.createVertexArray();
  gl.bindVertexArray(vao);
  const buf = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, buf);
  gl.bufferData(gl.ARRAY_BUFFER, capacity * 28, gl.DYNAMIC_DRAW);
  const lp = gl.getAttribLocation(prog.p, "aPos"), lc = gl.getAttribLocation(prog.p, "aColor");
  gl.enableVertexAttribArray(lp);
  gl.vertexAttribPointer(lp, 3, gl.FLOAT, false, 28, 0);
  gl.enableVertexAttribArray(lc);
  gl.vertexAttribPointer(lc, 4, gl.FLOAT, false, 28, 12);
  gl.bindVertexArray(null);
  return { vao, buf, capacity, count: 0 };
}
function fillLines(gl, lb, data) {
  gl.bindBuffer(gl.ARRAY_BUFFER, lb.buf);
  const n = data.length / 7;
  if (n > lb.capacity) {
    gl.bufferData(gl.ARRAY_BUFFER, data, gl.DYNAMIC_DRAW);
    lb.capacity = n;
  } else {
    gl.bufferSubData(gl.ARRAY_BUFFER, 0, data);
  }
  lb.count = n;
}

// ---- colours -------------------------------------------------------------

const KIND_COLOR = {
  robot: [0.55, 0.6, 0.68, 1], held: [0.24, 0.71, 0.35, 1], furniture: [0.72, 0.6, 0.45, 1],
  object: [0.24, 0.71, 0.35, 1], person: [0.94, 0.55, 0.24, 0.92],
};
const BASE_BODY = [0.36, 0.4, 0.47, 1];
function beamColor(d, safety) {
  if (d < safety) return [0.88, 0.13, 0.11, 0.95];
  const s = Math.min(Math.max((d - safety) / (2 * safety + 0.3), 0), 1);
  // near: orange → yellow → green: far
  const near = [0.96, 0.65, 0.14], mid = [0.85, 0.84, 0.2], far = [0.32, 0.72, 0.28];
  const c = s < 0.5 ? near.map((v, i) => v + (mid[i] - v) * 2 * s) : mid.map((v, i) => v + (far[i] - v) * (2 * s - 1));
  return [c[0], c[1], c[2], 0.9 - 0.4 * s];
}

// ---- the viewer ----------------------------------------------------------

async function main() {
  const meta = JSON.parse(document.getElementById("meta").textContent);
  const [time, pose, shown, points, label, mount, reading, beam, beamMount] = await Promise.all(
    ["time", "pose", "shown", "points", "label", "mount", "reading", "beam", "beam_mount"].map((n) => unpack(meta, n)),
  );
  const F = meta.frames, T = meta.tracks.length, P = meta.points.length, M = meta.mounts, B = meta.beams;
  const HIDDEN = meta.hidden;
  const duration = F > 0 ? time[F - 1] : 0;

  const canvas = document.getElementById("view");
  const gl = canvas.getContext("webgl2", { antialias: true });
  if (!gl) throw new Error("WebGL 2 is not available in this browser");
  const meshProg = program(gl, MESH_VS, MESH_FS);
  const lineProg = program(gl, LINE_VS, LINE_FS);
  const box = meshVao(gl, meshProg, boxMesh());
  const capsule = meshVao(gl, meshProg, capsuleMesh(20, 6));
  const beamLines = lineBuffer(gl, lineProg, 2 * B + 2);
  const hitPoints = lineBuffer(gl, lineProg, B + 1);
  const pathLines = lineBuffer(gl, lineProg, 1024);
  const gridLines = lineBuffer(gl, lineProg, 1024);

  // Track pose (world_from_local) at frame f.
  const trackPose = (t, f) => {
    const o = (t * 7) * F + f;
    return quatMat(pose[o], pose[o + F], pose[o + 2 * F], pose[o + 3 * F], pose[o + 4 * F], pose[o + 5 * F], pose[o + 6 * F]);
  };
  const mountPose = (m, f) => {
    const o = (m * 7) * F + f;
    return quatMat(mount[o], mount[o + F], mount[o + 2 * F], mount[o + 3 * F], mount[o + 4 * F], mount[o + 5 * F], mount[o + 6 * F]);
  };
  const pointAt = (p, f) => [points[(p * 3) * F + f], points[(p * 3 + 1) * F + f], points[(p * 3 + 2) * F + f]];

  // Scene bounds (for the camera): every shown track but people, and every
  // point.
  const lo = [Infinity, Infinity, 0], hi = [-Infinity, -Infinity, 0.5];
  const grow = (p) => {
    if (!Number.isFinite(p[0])) return;
    for (let k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], p[k]); hi[k] = Math.max(hi[k], p[k]); }
  };
  for (let t = 0; t < T; t++)
    for (let f = 0; f < F; f += Math.max(1, Math.floor(F / 200)))
      if (meta.tracks[t].kind !== "person" && shown[t * F + f] !== HIDDEN) grow([pose[t * 7 * F + f], pose[(t * 7 + 1) * F + f], pose[(t * 7 + 2) * F + f]]);
  for (let p = 0; p < P; p++) for (let f = 0; f < F; f++) grow(pointAt(p, f));
  if (!Number.isFinite(lo[0])) { lo[0] = lo[1] = -1; hi[0] = hi[1] = 1; }
  const centre = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, 0.5];
  const span = Math.max(hi[0] - lo[0], hi[1] - lo[1], 2);

  // Floor grid, 1 m, around the bounds.
  {
    const g = [], x0 = Math.floor(lo[0]) - 1, x1 = Math.ceil(hi[0]) + 1, y0 = Math.floor(lo[1]) - 1, y1 = Math.ceil(hi[1]) + 1;
    const c = [0.6, 0.64, 0.7, 0.6];
    for (let x = x0; x <= x1; x++) g.push(x, y0, 0, ...c, x, y1, 0, ...c);
    for (let y = y0; y <= y1; y++) g.push(x0, y, 0, ...c, x1, y, 0, ...c);
    fillLines(gl, gridLines, new Float32Array(g));
  }

  // Paths: segments between consecutive frames, by point, in frame order.
  const paths = meta.points.map((pt, p) => {
    const seg = [], frameOf = [];
    const color = pt.kind === "base" ? [0.16, 0.38, 0.79, 1] : [0.61, 0.22, 0.78, 1];
    for (let f = 1; f < F; f++) {
      const a = pointAt(p, f - 1), b = pointAt(p, f);
      if (!Number.isFinite(a[0]) || !Number.isFinite(b[0])) continue;
      if (pt.kind === "base") { a[2] = 0.004; b[2] = 0.004; }
      seg.push(...a, ...color, ...b, ...color);
      frameOf.push(f);
    }
    return { kind: pt.kind, seg: new Float32Array(seg), frameOf };
  });

  // Camera.
  const cam = { yaw: -2.2, pitch: 0.55, dist: span * 1.1, target: centre.slice() };
  let eye = [0, 0, 0];
  let dragging = null;
  canvas.addEventListener("pointerdown", (e) => { dragging = { x: e.clientX, y: e.clientY, pan: e.button !== 0 || e.shiftKey }; canvas.setPointerCapture(e.pointerId); });
  canvas.addEventListener("pointerup", () => { dragging = null; });
  canvas.addEventListener("contextmenu", (e) => e.preventDefault());
  canvas.addEventListener("pointermove", (e) => {
    if (!dragging) return;
    const dx = e.clientX - dragging.x, dy = e.clientY - dragging.y;
    dragging.x = e.clientX; dragging.y = e.clientY;
    if (dragging.pan) {
      const s = cam.dist * 0.0015;
      const right = [Math.sin(cam.yaw), -Math.cos(cam.yaw)], fwd = [Math.cos(cam.yaw), Math.sin(cam.yaw)];
      cam.target[0] += (dx * right[0] + dy * fwd[0]) * s;
      cam.target[1] += (dx * right[1] + dy * fwd[1]) * s;
    } else {
      cam.yaw -= dx * 0.006;
      cam.pitch = Math.min(1.55, Math.max(-0.2, cam.pitch + dy * 0.006));
    }
    draw();
  });
  canvas.addEventListener("wheel", (e) => { e.preventDefault(); cam.dist *= Math.exp(e.deltaY * 0.001); cam.dist = Math.min(Math.max(cam.dist, 0.3), 200); draw(); }, { passive: false });

  // Playback state.
  const playButton = document.getElementById("play"), slider = document.getElementById("slider");
  const speedBox = document.getElementById("speed"), showBeams = document.getElementById("show-beams"), showEmpty = document.getElementById("show-empty");
  slider.max = String(duration);
  slider.step = "0.01";
  let now = 0, playing = true, last = null;
  const setPlaying = (p) => { playing = p; playButton.textContent = p ? "Pause" : "Play"; last = null; };
  const fromHash = () => {
    const m = /(?:^|[#&])t=([0-9.eE+-]+)/.exec(location.hash);
    if (m && Number.isFinite(+m[1])) { now = Math.min(Math.max(+m[1], 0), duration); setPlaying(false); }
    // Optional camera: view=YAW,PITCH,DISTANCE[,X,Y,Z] (radians, metres).
    const v = /(?:^|[#&])view=([0-9.eE+,-]+)/.exec(location.hash);
    if (v) {
      const a = v[1].split(",").map(Number);
      if (a.length >= 3 && a.every(Number.isFinite)) {
        [cam.yaw, cam.pitch, cam.dist] = a;
        if (a.length >= 6) cam.target = a.slice(3, 6);
      }
    }
  };
  fromHash();
  window.addEventListener("hashchange", () => { fromHash(); draw(); });
  playButton.addEventListener("click", () => { if (!playing && now >= duration) now = 0; setPlaying(!playing); });
  slider.addEventListener("input", () => { now = +slider.value; setPlaying(false); draw(); });
  window.addEventListener("keydown", (e) => { if (e.code === "Space") { e.preventDefault(); playButton.click(); } });
  showBeams.addEventListener("change", () => draw());
  showEmpty.addEventListener("change", () => draw());

  const frameAt = (t) => {
    let a = 0, b = F - 1;
    if (F === 0) return -1;
    if (t <= time[0]) return 0;
    while (a < b) { const m = (a + b + 1) >> 1; if (time[m] <= t) a = m; else b = m - 1; }
    return a;
  };

  const phaseBox = document.getElementById("phase"), timeBox = document.getElementById("time");
  const beamData = new Float32Array(2 * B * 7), hitData = new Float32Array(B * 7);

  function drawMesh(mesh, model, scale, length, color) {
    gl.uniformMatrix4fv(meshProg.u.uModel, false, new Float32Array(model));
    gl.uniform3fv(meshProg.u.uScale, scale);
    gl.uniform1f(meshProg.u.uLength, length);
    gl.uniform4fv(meshProg.u.uColor, color);
    gl.bindVertexArray(mesh.vao);
    gl.drawElements(gl.TRIANGLES, mesh.count, gl.UNSIGNED_SHORT, 0);
  }
  function drawShape(world, s, color) {
    if (s.box) {
      const b = s.box;
      drawMesh(box, mul(world, quatMat(b[0], b[1], b[2], b[3], b[4], b[5], b[6])), [b[7], b[8], b[9]], 0, color);
    } else {
      const c = s.capsule;
      const p0 = [c[0], c[1], c[2]], axis = [c[3] - c[0], c[4] - c[1], c[5] - c[2]];
      drawMesh(capsule, mul(world, alongZ(p0, axis)), [c[6], c[6], c[6]], Math.hypot(...axis), color);
    }
  }

  function draw() {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.floor(canvas.clientWidth * dpr), h = Math.floor(canvas.clientHeight * dpr);
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    gl.viewport(0, 0, w, h);
    gl.clearColor(0.91, 0.93, 0.95, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.enable(gl.BLEND);
    gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
    const f = frameAt(now);
    slider.value = String(now);
    timeBox.textContent = `t = ${now.toFixed(2)} s of ${duration.toFixed(2)} s · frame ${f + 1}/${F}`;
    const lab = f >= 0 ? label[f] : HIDDEN;
    phaseBox.textContent = lab !== HIDDEN && meta.labels[lab] !== undefined ? meta.labels[lab] : "\u00a0";
    eye = [
      cam.target[0] + cam.dist * Math.cos(cam.pitch) * Math.cos(cam.yaw),
      cam.target[1] + cam.dist * Math.cos(cam.pitch) * Math.sin(cam.yaw),
      cam.target[2] + cam.dist * Math.sin(cam.pitch),
    ];
    const viewProj = mul(perspective(0.8, w / Math.max(h, 1), 0.05, 500), lookAt(eye, cam.target, [0, 0, 1]));
    const vp = new Float32Array(viewProj);

    gl.useProgram(lineProg.p);
    gl.uniformMatrix4fv(lineProg.u.uViewProj, false, vp);
    gl.uniform1f(lineProg.u.uPointSize, 1);
    gl.bindVertexArray(gridLines.vao);
    gl.drawArrays(gl.LINES, 0, gridLines.count);
    if (f < 0) return;

    // Bodies: opaque first, then see-through ones.
    gl.useProgram(meshProg.p);
    gl.uniformMatrix4fv(meshProg.u.uViewProj, false, vp);
    gl.uniform3fv(meshProg.u.uEye, eye);
    for (const pass of [0, 1]) {
      for (let t = 0; t < T; t++) {
        const k = shown[t * F + f];
        if (k === HIDDEN) continue;
        const tr = meta.tracks[t];
        const color = tr.kind === "robot" && tr.on_base ? BASE_BODY : KIND_COLOR[tr.kind] || KIND_COLOR.robot;
        if ((color[3] < 1) !== (pass === 1)) continue;
        drawShape(trackPose(t, f), tr.shapes[k], color);
      }
    }
    // Tool targets: small balls.
    for (let p = 0; p < P; p++) {
      if (meta.points[p].kind !== "target") continue;
      const a = pointAt(p, f);
      if (!Number.isFinite(a[0])) continue;
      drawShape([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, a[0], a[1], a[2], 1], { capsule: [0, 0, 0, 0, 0, 0, 0.018] }, [0.91, 0.21, 0.56, 0.85]);
    }

    gl.useProgram(lineProg.p);
    // Paths so far.
    for (const path of paths) {
      if (path.kind === "target") continue;
      let n = 0;
      while (n < path.frameOf.length && path.frameOf[n] <= f) n++;
      if (n === 0) continue;
      fillLines(gl, pathLines, path.seg.subarray(0, n * 14));
      gl.bindVertexArray(pathLines.vao);
      gl.drawArrays(gl.LINES, 0, pathLines.count);
    }
    // Beams.
    if (showBeams.checked && B > 0) {
      const mounts = [];
      for (let m = 0; m < M; m++) mounts.push(mountPose(m, f));
      let nl = 0, np = 0;
      for (let i = 0; i < B; i++) {
        const r = reading[i * F + f];
        const b = 8 * i, m = mounts[beamMount[i]];
        const o = apply(m, [beam[b], beam[b + 1], beam[b + 2]]);
        const d = rotate(m, [beam[b + 3], beam[b + 4], beam[b + 5]]);
        const range = beam[b + 6], safety = beam[b + 7];
        let len, color;
        if (r === 0xffff) {
          if (!showEmpty.checked) continue;
          len = range; color = [0.62, 0.66, 0.72, 0.07];
        } else if (r === 0xfffe) {
          len = 0.05; color = [0.8, 0.1, 0.8, 1];
        } else {
          len = r / 1000; color = beamColor(len, safety);
        }
        const e = [o[0] + d[0] * len, o[1] + d[1] * len, o[2] + d[2] * len];
        beamData.set([...o, ...color, ...e, ...color], nl * 14); nl++;
        if (r < 0xfffe) { hitData.set([...e, color[0], color[1], color[2], 1], np * 7); np++; }
      }
      gl.depthMask(false);
      fillLines(gl, beamLines, beamData.subarray(0, nl * 14));
      gl.bindVertexArray(beamLines.vao);
      gl.drawArrays(gl.LINES, 0, beamLines.count);
      fillLines(gl, hitPoints, hitData.subarray(0, np * 7));
      gl.uniform1f(lineProg.u.uPointSize, 3 * dpr);
      gl.bindVertexArray(hitPoints.vao);
      gl.drawArrays(gl.POINTS, 0, hitPoints.count);
      gl.depthMask(true);
    }
    gl.bindVertexArray(null);
  }

  window.addEventListener("resize", draw);
  function tick(ts) {
    if (playing) {
      if (last !== null) now += ((ts - last) / 1000) * +speedBox.value;
      if (now >= duration) { now = duration; setPlaying(false); }
      last = ts;
      draw();
    }
    requestAnimationFrame(tick);
  }
  draw();
  requestAnimationFrame(tick);
  document.body.dataset.ready = "1";
}

main().catch(fail);
