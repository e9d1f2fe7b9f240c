// The mps viewer page's own code (crates/assemble/src/html.rs puts it in the page after
// three.min.js). It reads the motion from the GLB embedded in the page (base64, in
// <script id="mps-glb">) and the ground marks from <script id="mps-data"> (JSON: title,
// fps, frames, route [[x, z]…], hips path, footprints [[x, z, heading, left]…], per-frame
// contact digits, foot joint names, the hips joint's name), then draws the body's bones
// (from the hips down), the route and the footprints, and plays the motion. Nothing is fetched: the page works from file://.
//
// Pose at frame f: every animation channel of the GLB sampled at its own f-th key time,
// written into the nodes' position/quaternion; world positions are three's matrixWorld,
// so the page shows exactly what the GLB holds.
//
// For tests, window.mpsViewer = {ready, frames, fps, seek(frame) → Promise,
// joints() → {name: [x, y, z]}} (world positions in metres, y up), body() → {hips, bones}
// (the joint the camera follows, the bones drawn), plus error (a message once loading
// failed).
(function () {
  'use strict';
  const T = window.MPS_THREE;
  const viewer = { ready: false, frames: 0, fps: 0, error: null, seek: seek, joints: joints, body: body };
  window.mpsViewer = viewer;

  const data = JSON.parse(document.getElementById('mps-data').textContent);
  const el = (id) => document.getElementById(id);
  const BONE_RADIUS_M = 0.018;
  const JOINT_RADIUS_M = 0.03;
  const COLOURS = {
    bone: 0xd9d4c7, joint: 0x3b4a5a, left: 0x2f6db5, right: 0xe07b24,
    route: 0xc9c9c9, path: 0x555555, ground: 0xf4f3ef, grid: 0xd8d6cf,
  };

  // ---- Scene, camera, controls.
  let renderer;
  try {
    renderer = new T.WebGLRenderer({ antialias: true });
  } catch (e) {
    fail('WebGL is not available in this browser: ' + e.message);
    return;
  }
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  el('view').appendChild(renderer.domElement);
  const scene = new T.Scene();
  scene.background = new T.Color(0xfbfaf7);
  const camera = new T.PerspectiveCamera(40, 1, 0.05, 500);
  const controls = new T.OrbitControls(camera, renderer.domElement);
  controls.enableDamping = false;
  scene.add(new T.HemisphereLight(0xffffff, 0x8a8478, 2.2));
  const sun = new T.DirectionalLight(0xffffff, 1.6);
  sun.position.set(3, 8, 4);
  scene.add(sun);
  drawGround();

  // ---- Playback state.
  let nodes = [];        // {name, object, endSite, parent (index or -1)}
  let channels = [];     // {apply(t)} one per GLB animation channel
  let keyTimes = null;   // the animation's key times (s), one per frame
  let bones = [];        // {mesh, a, b} a cylinder from node a to node b
  let spheres = [];      // {mesh, node}
  let feet = [-1, -1];   // node indices of the left and right foot
  let hips = 0;          // node index of the hips (the body's root; the camera follows it)
  let frame = 0, clock = 0, playing = true, last = null, renderWaiters = [];
  const hipsPos = new T.Vector3(), prevHips = new T.Vector3();

  const glb = base64ToBuffer(document.getElementById('mps-glb').textContent);
  new T.GLTFLoader().parse(glb, '', (gltf) => {
    loaded(gltf).catch((e) => fail('cannot show the motion: ' + e.message));
  }, (e) => fail('cannot read the embedded GLB: ' + (e && e.message ? e.message : e)));

  async function loaded(gltf) {
    const json = gltf.parser.json;
    const objects = await Promise.all(json.nodes.map((_, i) => gltf.parser.getDependency('node', i)));
    const index = new Map(objects.map((o, i) => [o, i]));
    nodes = json.nodes.map((n, i) => ({
      name: n.name,
      object: objects[i],
      endSite: !!(n.extras && n.extras.mps_end_site),
      parent: index.has(objects[i].parent) ? index.get(objects[i].parent) : -1,
    }));
    scene.add(gltf.scene);
    gltf.scene.visible = true;
    const clip = gltf.animations[0];
    if (!clip) throw new Error('the GLB has no animation');
    channels = clip.tracks.map((track) => {
      const parsed = T.PropertyBinding.parseTrackName(track.name);
      const node = T.PropertyBinding.findNode(gltf.scene, parsed.nodeName);
      if (!node) throw new Error('no node for the channel ' + track.name);
      const target = node[parsed.propertyName];
      const interpolant = track.createInterpolant();
      if (!keyTimes || track.times.length > keyTimes.length) keyTimes = track.times;
      return { apply: (t) => target.fromArray(interpolant.evaluate(t)) };
    });
    viewer.frames = keyTimes.length;
    viewer.fps = data.fps;
    feet = (data.feet || []).map((name) => nodes.findIndex((n) => n.name === name));
    hips = Math.max(0, nodes.findIndex((n) => n.name === data.hips));
    buildSkeleton();
    buildControls();
    pose(0);
    placeCamera();
    window.addEventListener('resize', resize);
    resize();
    requestAnimationFrame(tick);
    viewer.ready = true;
  }

  // ---- The skeleton: a sphere at every joint of the body (the hips and the joints below
  // them: a ground or static root above the hips is no bone), a cylinder along every bone.
  function buildSkeleton() {
    const body = nodes.map((_, i) => {
      for (let k = i; k >= 0; k = nodes[k].parent) if (k === hips) return true;
      return false;
    });
    const boneGeometry = new T.CylinderGeometry(BONE_RADIUS_M, BONE_RADIUS_M, 1, 10);
    boneGeometry.translate(0, 0.5, 0);
    const boneMaterial = new T.MeshStandardMaterial({ color: COLOURS.bone, roughness: 0.6 });
    const sphereGeometry = new T.SphereGeometry(1, 16, 12);
    nodes.forEach((n, i) => {
      if (!body[i]) return;
      if (n.parent >= 0 && body[n.parent]) {
        const mesh = new T.Mesh(boneGeometry, boneMaterial);
        scene.add(mesh);
        bones.push({ mesh: mesh, a: n.parent, b: i });
      }
      if (!n.endSite) {
        const material = new T.MeshStandardMaterial({ color: COLOURS.joint, roughness: 0.5 });
        const mesh = new T.Mesh(sphereGeometry, material);
        mesh.scale.setScalar(i === hips ? JOINT_RADIUS_M * 1.4 : JOINT_RADIUS_M);
        scene.add(mesh);
        spheres.push({ mesh: mesh, node: i });
      }
    });
  }

  const up = new T.Vector3(0, 1, 0), pa = new T.Vector3(), pb = new T.Vector3(), dir = new T.Vector3();
  function updateSkeleton() {
    for (const s of spheres) nodes[s.node].object.getWorldPosition(s.mesh.position);
    for (const b of bones) {
      nodes[b.a].object.getWorldPosition(pa);
      nodes[b.b].object.getWorldPosition(pb);
      dir.subVectors(pb, pa);
      const length = dir.length();
      b.mesh.position.copy(pa);
      b.mesh.scale.set(1, Math.max(length, 1e-6), 1);
      if (length > 1e-9) b.mesh.quaternion.setFromUnitVectors(up, dir.divideScalar(length));
    }
    // Contact highlighting: a planted foot's joint takes its footprint colour.
    const bits = data.contacts ? Number(data.contacts[frame] || 0) : 0;
    for (const s of spheres) {
      const side = feet.indexOf(s.node);
      const planted = side >= 0 && (bits & (1 << side)) !== 0;
      s.mesh.material.color.setHex(planted ? (side === 0 ? COLOURS.left : COLOURS.right) : COLOURS.joint);
    }
  }

  // ---- The ground: a plane, a 1 m grid, the route as a band, the hips' path, footprints.
  function drawGround() {
    const pts = data.route.concat(data.path);
    let [x0, z0, x1, z1] = [Infinity, Infinity, -Infinity, -Infinity];
    for (const [x, z] of pts) { x0 = Math.min(x0, x); x1 = Math.max(x1, x); z0 = Math.min(z0, z); z1 = Math.max(z1, z); }
    if (!isFinite(x0)) { x0 = z0 = -1; x1 = z1 = 1; }
    const size = Math.ceil(Math.max(x1 - x0, z1 - z0, 4) + 4);
    const cx = Math.round((x0 + x1) / 2), cz = Math.round((z0 + z1) / 2);
    data.bounds = { cx: (x0 + x1) / 2, cz: (z0 + z1) / 2, size: Math.max(x1 - x0, z1 - z0, 2) };
    const ground = new T.Mesh(new T.PlaneGeometry(size, size), new T.MeshStandardMaterial({ color: COLOURS.ground, roughness: 1 }));
    ground.rotation.x = -Math.PI / 2;
    ground.position.set(cx, -0.002, cz);
    scene.add(ground);
    const grid = new T.GridHelper(size, size, COLOURS.grid, COLOURS.grid);
    grid.position.set(cx, 0, cz);
    scene.add(grid);
    scene.add(band(data.route, 0.14, COLOURS.route, 0.001));
    if (data.route.length > 0) {
      const [sx, sz] = data.route[0];
      scene.add(disc(sx, sz, 0.12, 0x3c9a5f, 0.003));
      const [ex, ez] = data.route[data.route.length - 1];
      scene.add(disc(ex, ez, 0.09, 0xb54a3c, 0.004));
    }
    const path = new T.BufferGeometry();
    path.setAttribute('position', new T.Float32BufferAttribute(data.path.flatMap(([x, z]) => [x, 0.006, z]), 3));
    scene.add(new T.Line(path, new T.LineBasicMaterial({ color: COLOURS.path })));
    const print = new T.CircleGeometry(1, 20);
    print.rotateX(-Math.PI / 2);
    for (const [x, z, heading, left] of data.footprints) {
      const m = new T.Mesh(print, new T.MeshBasicMaterial({ color: left ? COLOURS.left : COLOURS.right }));
      m.scale.set(0.045, 1, 0.11);
      m.rotation.y = heading;
      m.position.set(x, 0.008, z);
      scene.add(m);
    }
  }

  // A flat band of the given width along a polyline of [x, z] points, at height y.
  function band(points, width, colour, y) {
    const pos = [], idx = [];
    for (let i = 0; i < points.length; i++) {
      const p = points[i], a = points[Math.max(i - 1, 0)], b = points[Math.min(i + 1, points.length - 1)];
      let dx = b[0] - a[0], dz = b[1] - a[1];
      const l = Math.hypot(dx, dz) || 1;
      dx /= l; dz /= l;
      const h = width / 2;
      pos.push(p[0] - dz * h, y, p[1] + dx * h, p[0] + dz * h, y, p[1] - dx * h);
      if (i > 0) { const k = 2 * i; idx.push(k - 2, k - 1, k, k - 1, k + 1, k); }
    }
    const g = new T.BufferGeometry();
    g.setAttribute('position', new T.Float32BufferAttribute(pos, 3));
    g.setIndex(idx);
    return new T.Mesh(g, new T.MeshBasicMaterial({ color: colour, side: 2 }));
  }

  function disc(x, z, r, colour, y) {
    const g = new T.CircleGeometry(r, 24);
    g.rotateX(-Math.PI / 2);
    const m = new T.Mesh(g, new T.MeshBasicMaterial({ color: colour }));
    m.position.set(x, y, z);
    return m;
  }

  // ---- Posing and playback.
  function pose(f) {
    frame = Math.max(0, Math.min(viewer.frames - 1, Math.round(f)));
    const t = keyTimes[frame];
    for (const c of channels) c.apply(t);
    scene.updateMatrixWorld(true);
    updateSkeleton();
    nodes[hips].object.getWorldPosition(hipsPos);
    if (el('follow').checked) {
      dir.subVectors(hipsPos, prevHips).setY(0);
      camera.position.add(dir);
      controls.target.add(dir);
    }
    prevHips.copy(hipsPos);
    showFrame();
  }

  function tick(now) {
    if (playing && last !== null && viewer.frames > 1) {
      const duration = (viewer.frames - 1) / viewer.fps;
      clock = (clock + ((now - last) / 1000) * Number(el('speed').value)) % duration;
      const f = Math.floor(clock * viewer.fps + 1e-6);
      if (f !== frame) pose(f);
    }
    last = now;
    controls.update();
    renderer.render(scene, camera);
    const waiting = renderWaiters;
    renderWaiters = [];
    waiting.forEach((resolve) => resolve());
    requestAnimationFrame(tick);
  }

  function setPlaying(on) {
    playing = on;
    el('play').textContent = on ? '❚❚' : '▶';
    el('play').title = on ? 'pause (space)' : 'play (space)';
  }

  function seekTo(f) {
    pose(f);
    clock = frame / viewer.fps;
  }

  // Pauses, shows frame f and resolves once that frame has been drawn.
  function seek(f) {
    if (!viewer.ready) return Promise.reject(new Error('the viewer is not ready'));
    setPlaying(false);
    seekTo(f);
    return new Promise((resolve) => renderWaiters.push(resolve));
  }

  // The world position of every joint and end site at the shown frame, metres.
  function body() {
    return { hips: nodes.length ? nodes[hips].name : null, bones: bones.length };
  }

  function joints() {
    const out = {};
    const p = new T.Vector3();
    for (const n of nodes) out[n.name] = n.object.getWorldPosition(p).toArray();
    return out;
  }

  function showFrame() {
    el('frame').textContent = 'frame ' + frame + ' / ' + (viewer.frames - 1);
    el('time').textContent = (frame / viewer.fps).toFixed(2) + ' s / ' + ((viewer.frames - 1) / viewer.fps).toFixed(2) + ' s';
    el('scrub').value = String(frame);
  }

  function buildControls() {
    el('scrub').max = String(viewer.frames - 1);
    el('play').addEventListener('click', () => setPlaying(!playing));
    el('scrub').addEventListener('input', (e) => { setPlaying(false); seekTo(Number(e.target.value)); });
    el('overview').addEventListener('click', () => { el('follow').checked = false; placeOverview(); });
    el('follow').addEventListener('change', () => { if (el('follow').checked) placeCamera(); });
    window.addEventListener('keydown', (e) => {
      if (e.target.tagName === 'INPUT' && e.target.type === 'range' && e.key !== ' ') return;
      if (e.key === ' ') { e.preventDefault(); setPlaying(!playing); }
      if (e.key === 'ArrowRight') { setPlaying(false); seekTo(frame + 1); }
      if (e.key === 'ArrowLeft') { setPlaying(false); seekTo(frame - 1); }
    });
    setPlaying(true);
  }

  // Follow: to the side of the walker, about 4 m away, looking at the hips.
  function placeCamera() {
    nodes[hips].object.getWorldPosition(hipsPos);
    prevHips.copy(hipsPos);
    controls.target.set(hipsPos.x, Math.max(hipsPos.y * 0.8, 0.5), hipsPos.z);
    camera.position.set(hipsPos.x + 2.5, hipsPos.y + 1.5, hipsPos.z + 2.9);
    controls.update();
  }

  // The whole route from above at an angle.
  function placeOverview() {
    const b = data.bounds;
    controls.target.set(b.cx, 0, b.cz);
    camera.position.set(b.cx + 0.1 * b.size, 0.7 * b.size + 2, b.cz + 0.75 * b.size + 2);
    controls.update();
  }

  function resize() {
    const w = el('view').clientWidth, h = el('view').clientHeight;
    renderer.setSize(w, h);
    camera.aspect = w / Math.max(h, 1);
    camera.updateProjectionMatrix();
  }

  function fail(message) {
    viewer.error = message;
    el('message').textContent = message;
    el('message').hidden = false;
    console.error('mps viewer: ' + message);
  }

  function base64ToBuffer(text) {
    const s = atob(text.replace(/\s+/g, ''));
    const bytes = new Uint8Array(s.length);
    for (let i = 0; i < s.length; i++) bytes[i] = s.charCodeAt(i);
    return bytes.buffer;
  }
})();
