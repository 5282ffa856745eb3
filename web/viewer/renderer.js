// Plain WebGL2 renderer of a list of mesh levels: one vertex/index buffer pair per level
// (so going back to an older level costs nothing), flat shading from screen-space
// derivatives (no normals to compute), an orbit camera fixed on the first level's bounds
// so later levels do not jump.

const VS = `#version 300 es
in vec3 pos;
uniform mat4 mvp, mv;
out vec3 vView;
void main() { vView = (mv * vec4(pos, 1.0)).xyz; gl_Position = mvp * vec4(pos, 1.0); }`;

const FS = `#version 300 es
precision highp float;
in vec3 vView;
out vec4 color;
void main() {
  vec3 n = normalize(cross(dFdx(vView), dFdy(vView)));
  float d = abs(n.z);  // headlight; abs: both windings lit
  color = vec4(vec3(0.86, 0.74, 0.52) * (0.3 + 0.7 * d), 1.0);
}`;

export const BACKGROUND = [0.10, 0.11, 0.13];

function compile(gl, type, src) {
  const s = gl.createShader(type);
  gl.shaderSource(s, src);
  gl.compileShader(s);
  if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
  return s;
}

// Column-major 4x4 helpers, in float64: the model translation (a level's origin, maybe 1e7
// away) cancels against the camera's in double before the product is rounded to float.
function mul(a, b) {
  const r = new Float64Array(16);
  for (let c = 0; c < 4; ++c)
    for (let i = 0; i < 4; ++i) {
      let s = 0;
      for (let k = 0; k < 4; ++k) s += a[k * 4 + i] * b[c * 4 + k];
      r[c * 4 + i] = s;
    }
  return r;
}
function perspective(fovy, aspect, near, far) {
  const f = 1 / Math.tan(fovy / 2), r = new Float64Array(16);
  r[0] = f / aspect; r[5] = f; r[10] = (far + near) / (near - far); r[11] = -1; r[14] = (2 * far * near) / (near - far);
  return r;
}
function rotation(yaw, pitch) {
  const cy = Math.cos(yaw), sy = Math.sin(yaw), cp = Math.cos(pitch), sp = Math.sin(pitch);
  // Rx(pitch) * Ry(yaw)
  return Float64Array.of(cy, sp * sy, -cp * sy, 0, 0, cp, sp, 0, sy, -sp * cy, cp * cy, 0, 0, 0, 0, 1);
}
function translation(x, y, z) {
  return Float64Array.of(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, x, y, z, 1);
}

export function createRenderer(canvas) {
  const gl = canvas.getContext('webgl2', { antialias: true, preserveDrawingBuffer: false });
  if (!gl) throw new Error('WebGL2 is not available');
  const prog = gl.createProgram();
  gl.attachShader(prog, compile(gl, gl.VERTEX_SHADER, VS));
  gl.attachShader(prog, compile(gl, gl.FRAGMENT_SHADER, FS));
  gl.bindAttribLocation(prog, 0, 'pos');
  gl.linkProgram(prog);
  if (!gl.getProgramParameter(prog, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(prog));
  const uMvp = gl.getUniformLocation(prog, 'mvp'), uMv = gl.getUniformLocation(prog, 'mv');
  // Software GL (SwiftShader) compiles the program at its first draw, ~0.2 s, and compiles
  // again for a new pipeline state: do both now, with one degenerate triangle drawn as
  // draw() draws a level (canvas at its display size, depth test, 32-bit indices), instead
  // of when the first level arrives (fresh pages showed their first level 54-71 ms after
  // decoding it, web/README.md eighth session).
  {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.round(canvas.clientWidth * dpr), h = Math.round(canvas.clientHeight * dpr);
    if (w > 0 && h > 0 && (canvas.width !== w || canvas.height !== h)) { canvas.width = w; canvas.height = h; }
    gl.viewport(0, 0, canvas.width, canvas.height);
    gl.clearColor(...BACKGROUND, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    const vao = gl.createVertexArray(), vb = gl.createBuffer(), ib = gl.createBuffer();
    gl.bindVertexArray(vao);
    gl.bindBuffer(gl.ARRAY_BUFFER, vb);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(9), gl.STATIC_DRAW);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 0, 0);
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ib);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, new Uint32Array([0, 1, 2]), gl.STATIC_DRAW);
    gl.enable(gl.DEPTH_TEST);
    gl.useProgram(prog);
    gl.uniformMatrix4fv(uMvp, false, new Float32Array(16));
    gl.uniformMatrix4fv(uMv, false, new Float32Array(16));
    gl.drawElements(gl.TRIANGLES, 3, gl.UNSIGNED_INT, 0);
    gl.bindVertexArray(null);
    gl.finish();
    gl.deleteVertexArray(vao);
    gl.deleteBuffer(vb);
    gl.deleteBuffer(ib);
  }

  let levels = [];   // { vao, buffers, count, origin }
  let current = -1, center = [0, 0, 0], radius = 1, haveCamera = false;
  let yaw = 0, pitch = 0, zoom = 1, pending = null, frame = 0, drewThisFrame = false;

  // positions: float32 relative to origin; the camera's centre is in world coordinates.
  function fitCamera(positions, origin) {
    let lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < positions.length; i += 3)
      for (let d = 0; d < 3; ++d) {
        const v = positions[i + d];
        if (v < lo[d]) lo[d] = v;
        if (v > hi[d]) hi[d] = v;
      }
    center = lo.map((l, d) => origin[d] + (l + hi[d]) / 2);
    radius = Math.max(1e-12, Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2);
    // Look along the thinnest extent: the widest silhouette (a side view of an animal).
    const ext = hi.map((h, d) => h - lo[d]);
    const thin = ext.indexOf(Math.min(...ext));
    yaw = thin === 0 ? -Math.PI / 2 : 0;
    pitch = thin === 1 ? Math.PI / 2 : 0;
    haveCamera = true;
  }

  // view: world to camera; mv and mvp: a level's vertices (relative to `origin`) to camera
  // and clip space; mvp with the default origin 0 maps world coordinates.
  function matrices(origin = [0, 0, 0]) {
    const w = canvas.clientWidth || canvas.width, h = canvas.clientHeight || canvas.height;
    const fov = (35 * Math.PI) / 180, dist = (radius / Math.sin(fov / 2)) * 1.05 * zoom;
    const toCenter = translation(origin[0] - center[0], origin[1] - center[1], origin[2] - center[2]);
    const mv = mul(translation(0, 0, -dist), mul(rotation(yaw, pitch), toCenter));
    const proj = perspective(fov, w / h, Math.max(dist - 2 * radius, dist * 1e-3), dist + 2 * radius);
    return { mv, mvp: mul(proj, mv) };
  }

  function draw() {
    frame = 0;
    const dpr = window.devicePixelRatio || 1;
    const w = Math.round(canvas.clientWidth * dpr), h = Math.round(canvas.clientHeight * dpr);
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    gl.viewport(0, 0, canvas.width, canvas.height);
    gl.clearColor(...BACKGROUND, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    const l = levels[current];
    if (l) {
      const { mv, mvp } = matrices(l.origin);
      gl.enable(gl.DEPTH_TEST);
      gl.useProgram(prog);
      gl.uniformMatrix4fv(uMvp, false, new Float32Array(mvp));
      gl.uniformMatrix4fv(uMv, false, new Float32Array(mv));
      gl.bindVertexArray(l.vao);
      gl.drawElements(gl.TRIANGLES, l.count, gl.UNSIGNED_INT, 0);
      gl.bindVertexArray(null);
    }
    // Callbacks run at the next frame, once this one was handed to the compositor: the
    // level is then on screen (an upper bound by up to one frame).
    const cb = pending;
    pending = null;
    if (cb) requestAnimationFrame(cb);
  }

  function redraw(cb) {
    if (cb) {
      const prev = pending;
      pending = prev ? () => { prev(); cb(); } : cb;
    }
    if (!frame) frame = requestAnimationFrame(draw);
  }

  // Orbit with the pointer, zoom with the wheel.
  let drag = null;
  canvas.addEventListener('pointerdown', (e) => { drag = [e.clientX, e.clientY]; canvas.setPointerCapture(e.pointerId); });
  canvas.addEventListener('pointerup', () => { drag = null; });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag) return;
    yaw += (e.clientX - drag[0]) * 0.01;
    pitch = Math.max(-1.5, Math.min(1.5, pitch + (e.clientY - drag[1]) * 0.01));
    drag = [e.clientX, e.clientY];
    redraw();
  });
  canvas.addEventListener('wheel', (e) => { e.preventDefault(); zoom *= Math.exp(e.deltaY * 0.001); redraw(); }, { passive: false });
  window.addEventListener('resize', () => redraw());

  return {
    /** positions: float32 relative to origin (NmshLevel.positionsF32() and .origin). */
    addLevel(positions, indices, origin = [0, 0, 0]) {
      if (!haveCamera) fitCamera(positions, origin);
      const vao = gl.createVertexArray();
      gl.bindVertexArray(vao);
      const vb = gl.createBuffer(), ib = gl.createBuffer();
      gl.bindBuffer(gl.ARRAY_BUFFER, vb);
      gl.bufferData(gl.ARRAY_BUFFER, positions, gl.STATIC_DRAW);
      gl.enableVertexAttribArray(0);
      gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 0, 0);
      gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ib);
      gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, indices, gl.STATIC_DRAW);
      gl.bindVertexArray(null);
      levels.push({ vao, buffers: [vb, ib], count: indices.length, origin: Array.from(origin) });
    },
    /**
     * Shows level i; cb runs at the start of the frame after the one that drew it. The first
     * show() of a frame draws at once rather than at the next animation frame (a new level
     * is not held back by up to a frame); later ones in the same frame wait for it.
     */
    show(i, cb) {
      current = i;
      if (drewThisFrame) return redraw(cb);
      drewThisFrame = true;
      requestAnimationFrame(() => { drewThisFrame = false; });
      if (frame) cancelAnimationFrame(frame);
      if (cb) {
        const prev = pending;
        pending = prev ? () => { prev(); cb(); } : cb;
      }
      draw();
    },
    clear() {
      for (const l of levels) { gl.deleteVertexArray(l.vao); l.buffers.forEach((b) => gl.deleteBuffer(b)); }
      levels = [];
      current = -1;
      haveCamera = false;
      yaw = pitch = 0;
      zoom = 1;
      redraw();
    },
    /** The view-projection of the current view (column-major; world coordinates), for tests. */
    mvp: () => Array.from(matrices().mvp),
  };
}
