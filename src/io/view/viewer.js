// sbmpc view: draws the scene document (<script id="sbmpc-scene">, made by src/io/view.cpp) with
// three.js r111 (embedded in the page, global THREE, with THREE.OrbitControls).
//
// Frame: the scenario's numbers as written, in a right-handed frame drawn with +z UP on the screen
// (camera.up = +z). kinematic3d reads z as up (depths negative: the seabed lies low); the NPS AUV II
// models' NED numbers (z down) are drawn the same way, z increasing upward, as
// examples/plot_paths_3d.py and the dissertation's figures draw them, and their scenario files keep
// the dissertation's negative depths, so deeper still looks lower. 2-D scenarios lie in the plane
// z = 0, seen from above (x to the right, y up the screen); their obstacles, infinite prisms along z,
// are drawn as flat prisms under that plane.
//
// Status for tests and people: document.body.dataset.viewStatus is "loading", then "ready" after the
// first frame is drawn, or "error: <message>" (any JavaScript error, recorded by the page's first script).
(function () {
  'use strict';
  var body = document.body;
  function fail(msg) { if (window.sbmpcRecordError) window.sbmpcRecordError(msg); else throw new Error(msg); }

  var scene = JSON.parse(document.getElementById('sbmpc-scene').textContent);
  var dim = scene.dimension;
  var PALETTE = ['#ff6a00', '#0072ce', '#c2185b', '#009e73', '#7b3fb5', '#a07800', '#00a3c4', '#6d4c41'];
  var OBSTACLE = 0x8a9bb0, MOVING = 0x9c86c4, TERRAIN_LOW = new THREE.Color('#6b5a3e'),
    TERRAIN_HIGH = new THREE.Color('#d9c9a3'), GOAL = 0x2ca02c, START = 0x222222, BOUNDS = 0x5a6573;

  // ---------------------------------------------------------------- extent of the scene
  var box = new THREE.Box3(), items = [];  // items: the balls (centre, radius) the camera frames
  function grow(p, r) {
    if (p === null || p === undefined) return;
    r = r || 0;
    for (var i = 0; i < 3; ++i) if (p[i] === null || !isFinite(p[i])) return;
    items.push({ c: new THREE.Vector3(p[0], p[1], p[2]), r: r });
    box.expandByPoint(new THREE.Vector3(p[0] - r, p[1] - r, p[2] - r));
    box.expandByPoint(new THREE.Vector3(p[0] + r, p[1] + r, p[2] + r));
  }
  grow(scene.start.position, scene.vehicle_radius);
  grow(scene.goal.center, scene.goal.radius);
  scene.overlays.forEach(function (o) {
    o.position.forEach(function (p) { grow(p); });
    (o.replans || []).forEach(function (r) { r.horizon.forEach(function (p) { grow(p); }); });
  });
  scene.obstacles.forEach(function (ob) {
    if (ob.type === 'sphere') grow(ob.center, ob.radius);
    else if (ob.type === 'box') grow(ob.center, 0.5 * Math.hypot(ob.size[0], ob.size[1], ob.size[2]));
    else if (ob.type === 'polygon') ob.vertices.forEach(function (v) {
      grow([v[0], v[1], ob.z_range[0] === null ? 0 : ob.z_range[0]]);
      grow([v[0], v[1], ob.z_range[1] === null ? 0 : ob.z_range[1]]);
    });
    else if (ob.type === 'heightmap') {
      grow([ob.x[0], ob.y[0], ob.base]);
      grow([ob.x[ob.x.length - 1], ob.y[ob.y.length - 1], ob.base]);
    }
  });
  // The camera frames this content (start, goal, paths, horizons, obstacles); the state bounds
  // only when there is nothing else (they are often much larger than what happens inside them).
  var bmin = scene.bounds.min, bmax = scene.bounds.max;
  var boundsFinite = [0, 1, 2].every(function (i) { return bmin[i] !== null && bmax[i] !== null; });
  if (boundsFinite && box.isEmpty()) { grow(bmin); grow(bmax); }
  if (box.isEmpty()) { box.expandByPoint(new THREE.Vector3(-1, -1, -1)); box.expandByPoint(new THREE.Vector3(1, 1, 1)); }
  var size = box.getSize(new THREE.Vector3());
  var L = Math.max(size.x, size.y, size.z, 1e-3);  // the scene's scale: marker and tube sizes follow it
  var flat = 0.03 * L;                               // 2-D: height of the drawn prisms (under z = 0)

  // ---------------------------------------------------------------- renderer, camera, controls
  var host = document.getElementById('view');
  var renderer;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  } catch (e) {
    fail('WebGL is not available: ' + e.message);
    return;
  }
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setClearColor(0xf4f6f9, 1);
  host.appendChild(renderer.domElement);
  var world = new THREE.Scene();
  var camera = new THREE.PerspectiveCamera(40, 1, L * 1e-3, L * 100);
  camera.up.set(0, 0, 1);
  var controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.screenSpacePanning = true;
  world.add(new THREE.AmbientLight(0xffffff, 0.62));
  var sun = new THREE.DirectionalLight(0xffffff, 0.55);
  sun.position.set(0.4, -0.7, 1.0);
  world.add(sun);

  function v3(p) { return new THREE.Vector3(p[0], p[1], dim === 2 ? 0 : p[2]); }
  function lambert(color, opacity) {
    return new THREE.MeshLambertMaterial({ color: color, transparent: opacity < 1, opacity: opacity,
      depthWrite: opacity >= 1 });
  }

  // ---------------------------------------------------------------- labels (canvas sprites)
  function label(text, at, color, scale) {
    var c = document.createElement('canvas'), g = c.getContext('2d'), px = 40;
    g.font = 'bold ' + px + 'px sans-serif';
    c.width = Math.ceil(g.measureText(text).width) + 16; c.height = px + 16;
    g.font = 'bold ' + px + 'px sans-serif';
    g.fillStyle = color || '#3c4654'; g.textBaseline = 'middle';
    g.fillText(text, 8, c.height / 2);
    var tex = new THREE.CanvasTexture(c);
    tex.minFilter = THREE.LinearFilter;
    // A constant size on the screen (no perspective: a label near the camera stays legible, not huge).
    var s = new THREE.Sprite(new THREE.SpriteMaterial({ map: tex, depthTest: false, transparent: true,
      sizeAttenuation: false }));
    var h = scale || 0.032;
    s.scale.set(h * c.width / c.height, h, 1);
    s.position.copy(at);
    s.renderOrder = 10;
    world.add(s);
    return s;
  }
  function fmt(x) { return Math.abs(x) >= 100 ? x.toFixed(0) : (+x.toFixed(2)).toString(); }

  // ---------------------------------------------------------------- bounds, floor grid, axes
  var floorZ = dim === 2 ? -flat - 1e-3 * L : box.min.z;
  if (boundsFinite) {
    var bsz = new THREE.Vector3(bmax[0] - bmin[0], bmax[1] - bmin[1], dim === 2 ? 0 : bmax[2] - bmin[2]);
    var bmid = new THREE.Vector3((bmin[0] + bmax[0]) / 2, (bmin[1] + bmax[1]) / 2, dim === 2 ? floorZ : (bmin[2] + bmax[2]) / 2);
    var edges;
    if (dim === 2) {
      var loop = new THREE.BufferGeometry().setFromPoints([
        new THREE.Vector3(bmin[0], bmin[1], floorZ), new THREE.Vector3(bmax[0], bmin[1], floorZ),
        new THREE.Vector3(bmax[0], bmax[1], floorZ), new THREE.Vector3(bmin[0], bmax[1], floorZ)]);
      edges = new THREE.LineLoop(loop, new THREE.LineBasicMaterial({ color: BOUNDS }));
    } else {
      edges = new THREE.LineSegments(new THREE.EdgesGeometry(new THREE.BoxBufferGeometry(
        Math.max(bsz.x, 1e-9), Math.max(bsz.y, 1e-9), Math.max(bsz.z, 1e-9))),
        new THREE.LineBasicMaterial({ color: BOUNDS }));
      edges.position.copy(bmid);
      floorZ = bmin[2] - 1e-3 * L;  // just under the lowest state (no z-fighting with flat terrain)
    }
    world.add(edges);
    label('x ' + fmt(bmax[0]), new THREE.Vector3(bmax[0], bmin[1], floorZ), '#5a6573', 0.03);
    label('y ' + fmt(bmax[1]), new THREE.Vector3(bmin[0], bmax[1], floorZ), '#5a6573', 0.03);
    label('(' + fmt(bmin[0]) + ', ' + fmt(bmin[1]) + (dim === 3 ? ', ' + fmt(bmin[2]) : '') + ')',
      new THREE.Vector3(bmin[0], bmin[1], floorZ), '#5a6573', 0.03);
    if (dim === 3) label('z ' + fmt(bmax[2]), new THREE.Vector3(bmin[0], bmin[1], bmax[2]), '#5a6573', 0.03);
  }
  (function floorGrid() {
    var gx0 = boundsFinite ? bmin[0] : box.min.x, gx1 = boundsFinite ? bmax[0] : box.max.x;
    var gy0 = boundsFinite ? bmin[1] : box.min.y, gy1 = boundsFinite ? bmax[1] : box.max.y;
    var span = Math.max(gx1 - gx0, gy1 - gy0);
    if (!(span > 0)) return;
    var step = Math.pow(10, Math.floor(Math.log10(span / 5)));
    if (span / step > 20) step *= 5; else if (span / step > 10) step *= 2;
    var pts = [];
    for (var x = Math.ceil(gx0 / step) * step; x <= gx1 + 1e-9; x += step) pts.push(x, gy0, floorZ, x, gy1, floorZ);
    for (var y = Math.ceil(gy0 / step) * step; y <= gy1 + 1e-9; y += step) pts.push(gx0, y, floorZ, gx1, y, floorZ);
    var g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.Float32BufferAttribute(pts, 3));
    world.add(new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: 0xc9d1db })));
  })();

  // ---------------------------------------------------------------- obstacles
  var obstacles = [];  // {mesh, ghost, base (Vector3), velocity (Vector3), hidden, reveal}
  scene.obstacles.forEach(function (ob, i) {
    var geo, pos = new THREE.Vector3(), yaw = 0;
    if (ob.type === 'sphere') {
      if (dim === 2) {
        geo = new THREE.CylinderBufferGeometry(ob.radius, ob.radius, flat, 40);
        geo.rotateX(Math.PI / 2);
        pos.set(ob.center[0], ob.center[1], -flat / 2);
      } else {
        geo = new THREE.SphereBufferGeometry(ob.radius, 28, 18);
        pos.copy(v3(ob.center));
      }
    } else if (ob.type === 'box') {
      var sz = dim === 2 ? flat : ob.size[2];
      geo = new THREE.BoxBufferGeometry(Math.max(ob.size[0], 1e-6), Math.max(ob.size[1], 1e-6), Math.max(sz, 1e-6));
      pos.set(ob.center[0], ob.center[1], dim === 2 ? -flat / 2 : ob.center[2]);
      yaw = ob.yaw;
    } else if (ob.type === 'polygon') {
      var shape = new THREE.Shape(ob.vertices.map(function (v) { return new THREE.Vector2(v[0], v[1]); }));
      var z0 = dim === 2 ? -flat : ob.z_range[0], z1 = dim === 2 ? 0 : ob.z_range[1];
      geo = new THREE.ExtrudeBufferGeometry(shape, { depth: Math.max(z1 - z0, 1e-4 * L), bevelEnabled: false });
      pos.set(0, 0, z0);
    } else if (ob.type === 'heightmap') {
      var nx = ob.x.length, ny = ob.y.length, verts = [], cols = [], idx = [];
      var zlo = Infinity, zhi = -Infinity;
      ob.z.forEach(function (row) { row.forEach(function (z) { zlo = Math.min(zlo, z); zhi = Math.max(zhi, z); }); });
      var c = new THREE.Color();
      for (var r = 0; r < ny; ++r) for (var k = 0; k < nx; ++k) {
        var z = ob.z[r][k];
        verts.push(ob.x[k], ob.y[r], z);
        c.copy(TERRAIN_LOW).lerp(TERRAIN_HIGH, zhi > zlo ? (z - zlo) / (zhi - zlo) : 0.5);
        cols.push(c.r, c.g, c.b);
      }
      // Each cell split along its diagonal from (i, j) to (i + 1, j + 1), as the collision model does.
      for (var r2 = 0; r2 + 1 < ny; ++r2) for (var k2 = 0; k2 + 1 < nx; ++k2) {
        var a = r2 * nx + k2, b = a + 1, d = a + nx, e = d + 1;
        idx.push(a, b, e, a, e, d);
      }
      geo = new THREE.BufferGeometry();
      geo.setAttribute('position', new THREE.Float32BufferAttribute(verts, 3));
      geo.setAttribute('color', new THREE.Float32BufferAttribute(cols, 3));
      geo.setIndex(idx);
      geo.computeVertexNormals();
      var terrain = new THREE.Mesh(geo, new THREE.MeshLambertMaterial({ vertexColors: THREE.VertexColors,
        side: THREE.DoubleSide }));
      world.add(terrain);
      obstacles.push({ mesh: terrain, ghost: null, base: new THREE.Vector3(), velocity: new THREE.Vector3(),
        hidden: ob.hidden, reveal: Infinity });
      return;
    } else {
      fail('obstacles[' + i + ']: unknown type ' + ob.type);
      return;
    }
    var vel = v3(ob.velocity);
    var moving = vel.lengthSq() > 0;
    var mesh = new THREE.Mesh(geo, lambert(moving ? MOVING : OBSTACLE, 1));
    mesh.position.copy(pos); mesh.rotation.z = yaw;
    world.add(mesh);
    var ghost = null;
    if (ob.hidden) {  // drawn as an outline until the run reveals it
      ghost = dim === 2 || ob.type !== 'sphere'
        ? new THREE.LineSegments(new THREE.EdgesGeometry(geo, 30), new THREE.LineBasicMaterial({ color: 0x6f8196 }))
        : new THREE.Mesh(new THREE.SphereBufferGeometry(ob.radius, 12, 8),
          new THREE.MeshBasicMaterial({ color: OBSTACLE, wireframe: true, transparent: true, opacity: 0.45 }));
      ghost.position.copy(pos); ghost.rotation.z = yaw;
      world.add(ghost);
    }
    obstacles.push({ mesh: mesh, ghost: ghost, base: pos.clone(), velocity: vel, hidden: ob.hidden, reveal: Infinity });
  });

  // ---------------------------------------------------------------- start and goal
  var markSize = Math.max(0.012 * L, scene.vehicle_radius);
  var start = new THREE.Mesh(new THREE.SphereBufferGeometry(markSize, 20, 14), lambert(START, 1));
  start.position.copy(v3(scene.start.position));
  world.add(start);
  var gr = Math.max(scene.goal.radius, 0.006 * L), goalGeo;
  if (dim === 2) {
    goalGeo = new THREE.CylinderBufferGeometry(gr, gr, 0.2 * flat, 48);
    goalGeo.rotateX(Math.PI / 2);
  } else {
    goalGeo = new THREE.SphereBufferGeometry(gr, 32, 20);
  }
  var goal = new THREE.Mesh(goalGeo, lambert(GOAL, 0.45));
  goal.position.copy(v3(scene.goal.center));
  goal.renderOrder = 5;
  world.add(goal);
  var goalRing = new THREE.Mesh(new THREE.TorusBufferGeometry(gr, 0.05 * gr + 0.001 * L, 8, 48),
    new THREE.MeshBasicMaterial({ color: GOAL }));
  goalRing.position.copy(goal.position);
  world.add(goalRing);
  if (dim === 3) {  // plumb lines from start and goal down to the floor: where they are in x-y
    var plumb = new THREE.BufferGeometry().setFromPoints([
      start.position, new THREE.Vector3(start.position.x, start.position.y, floorZ),
      goal.position, new THREE.Vector3(goal.position.x, goal.position.y, floorZ)]);
    world.add(new THREE.LineSegments(plumb, new THREE.LineBasicMaterial({ color: 0x7a8594 })));
  }

  // ---------------------------------------------------------------- paths, markers, horizons
  function PolylineCurve(points) {
    THREE.Curve.call(this);
    this.points = points;
    this.acc = [0];
    for (var i = 1; i < points.length; ++i) this.acc.push(this.acc[i - 1] + points[i].distanceTo(points[i - 1]));
  }
  PolylineCurve.prototype = Object.create(THREE.Curve.prototype);
  PolylineCurve.prototype.constructor = PolylineCurve;
  PolylineCurve.prototype.getPoint = function (u, target) {
    target = target || new THREE.Vector3();
    var n = this.points.length, total = this.acc[n - 1], s = Math.min(Math.max(u, 0), 1) * total;
    var lo = 0, hi = n - 1;
    while (hi - lo > 1) { var mid = (lo + hi) >> 1; if (this.acc[mid] <= s) lo = mid; else hi = mid; }
    var seg = this.acc[hi] - this.acc[lo], f = seg > 0 ? (s - this.acc[lo]) / seg : 0;
    return target.copy(this.points[lo]).lerp(this.points[hi], f);
  };
  function tube(points, radius, material) {
    var uniq = points.filter(function (p, i) { return i === 0 || p.distanceTo(points[i - 1]) > 1e-9; });
    if (uniq.length < 2) {  // a path that stays at one point (or none: no_path, limit_reached)
      var dot = new THREE.Mesh(new THREE.SphereBufferGeometry(radius * 1.5, 12, 8), material);
      if (uniq.length) dot.position.copy(uniq[0]);
      dot.visible = uniq.length > 0;
      dot.userData = {};
      return dot;
    }
    var curve = new PolylineCurve(uniq);
    curve.arcLengthDivisions = Math.min(20000, Math.max(200, 4 * uniq.length));
    var segs = Math.min(4000, Math.max(64, 3 * uniq.length));
    var mesh = new THREE.Mesh(new THREE.TubeBufferGeometry(curve, segs, radius, 8, false), material);
    mesh.userData = { segments: segs, radial: 8 };  // TubeBufferGeometry: 6 * radial indices per segment
    return mesh;
  }
  /// Arc length along the polyline `pts` at time t (times `ts`).
  function lengthAt(pts, ts, t) {
    var s = 0;
    for (var i = 1; i < pts.length; ++i) {
      var d = pts[i].distanceTo(pts[i - 1]);
      if (ts[i] <= t) { s += d; continue; }
      if (ts[i] > ts[i - 1] && t > ts[i - 1]) s += d * (t - ts[i - 1]) / (ts[i] - ts[i - 1]);
      break;
    }
    return s;
  }
  var tubeR = 0.0045 * L;
  var tEnd = 0;
  var runs = [];
  var tracks = scene.overlays.map(function (o, k) {
    var color = PALETTE[k % PALETTE.length];
    var pts = o.position.map(v3);
    // The path travelled up to the slider's time in the overlay's colour, the rest faded.
    var path = tube(pts, tubeR, new THREE.MeshBasicMaterial({ color: color }));
    world.add(path);
    var ahead = null, total = 0;
    if (path.userData.segments) {
      ahead = new THREE.Mesh(path.geometry.clone(), new THREE.MeshBasicMaterial({ color: color, transparent: true,
        opacity: 0.2, depthWrite: false }));
      world.add(ahead);
      total = lengthAt(pts, o.t, Infinity);
    }
    // The vehicle: a cone along its body x axis, oriented by the ZYX Euler angles (phi, theta, psi).
    var len = Math.max(4 * scene.vehicle_radius, 0.06 * L);
    var cone = new THREE.ConeBufferGeometry(0.3 * len, len, 20);
    cone.rotateZ(-Math.PI / 2);
    var marker = new THREE.Group();
    marker.add(new THREE.Mesh(cone, new THREE.MeshLambertMaterial({ color: new THREE.Color(color).multiplyScalar(0.8) })));
    if (scene.vehicle_radius > 0) {
      marker.add(new THREE.Mesh(new THREE.SphereBufferGeometry(scene.vehicle_radius, 20, 14), lambert(color, 0.25)));
    }
    marker.visible = pts.length > 0;
    world.add(marker);
    var horizons = [];
    if (o.kind === 'run') {
      var light = '#' + new THREE.Color(color).lerp(new THREE.Color('#ffffff'), 0.45).getHexString();
      var hmat = new THREE.MeshBasicMaterial({ color: light, transparent: true, opacity: 0.95, depthTest: dim === 3 });
      o.replans.forEach(function (r) {
        if (!r.horizon.length) return;
        var h = tube(r.horizon.map(v3), 0.7 * tubeR, hmat);
        h.visible = false;
        h.renderOrder = 4;
        world.add(h);
        horizons.push({ t: r.t, mesh: h });
        tEnd = Math.max(tEnd, r.t);
      });
      runs.push(o);
    }
    if (o.t.length) tEnd = Math.max(tEnd, o.t[o.t.length - 1]);
    return { overlay: o, color: color, marker: marker, horizons: horizons, shown: -1, path: path, ahead: ahead,
      points: pts, total: total };
  });
  // Obstacles move (at their velocity) and hidden ones appear when sensed only in a closed-loop run:
  // a plan sees every obstacle known and fixed at its t = 0 position (docs/scenario-format.md, 7).
  var animateWorld = runs.length > 0;
  runs.forEach(function (o) {
    o.revealed.forEach(function (r) { var ob = obstacles[r.obstacle]; ob.reveal = Math.min(ob.reveal, r.t); });
  });

  // ---------------------------------------------------------------- time
  var now = 0;
  var tmp = new THREE.Vector3();
  function at(arr, i, j, f) { var a = arr[i], b = arr[j]; return [0, 1, 2].map(function (c) { return a[c] + (b[c] - a[c]) * f; }); }
  function setTime(t) {
    if (!isFinite(t)) throw new Error('setTime: time ' + t + ' is not a number');
    now = Math.min(Math.max(t, 0), tEnd);
    tracks.forEach(function (tr) {
      var o = tr.overlay, n = o.t.length;
      if (n) {
        var lo = 0, hi = n - 1;
        if (now <= o.t[0]) hi = 0; else if (now >= o.t[n - 1]) lo = hi = n - 1;
        else while (hi - lo > 1) { var mid = (lo + hi) >> 1; if (o.t[mid] <= now) lo = mid; else hi = mid; }
        var f = hi > lo ? (now - o.t[lo]) / (o.t[hi] - o.t[lo]) : 0;
        tr.marker.position.copy(v3(at(o.position, lo, hi, f)));
        var att = at(o.attitude, lo, hi, f);
        tr.marker.rotation.set(att[0], att[1], att[2], 'ZYX');
        if (tr.ahead) {
          var u = tr.total > 0 ? lengthAt(tr.points, o.t, now) / tr.total : 1, d = tr.path.userData;
          var k = Math.min(d.segments, Math.ceil(u * d.segments - 1e-9));
          tr.path.geometry.setDrawRange(0, 6 * d.radial * k);
          tr.ahead.geometry.setDrawRange(6 * d.radial * k, Infinity);
        }
      }
      var show = -1;
      tr.horizons.forEach(function (h, i) { if (h.t <= now + 1e-9) show = i; });
      if (show !== tr.shown) {
        if (tr.shown >= 0) tr.horizons[tr.shown].mesh.visible = false;
        if (show >= 0) tr.horizons[show].mesh.visible = true;
        tr.shown = show;
      }
    });
    if (animateWorld) obstacles.forEach(function (ob) {
      tmp.copy(ob.velocity).multiplyScalar(now).add(ob.base);
      if (ob.ghost) ob.ghost.position.copy(tmp);
      ob.mesh.position.copy(tmp);
      if (ob.hidden) { var known = now >= ob.reveal; ob.mesh.visible = known; if (ob.ghost) ob.ghost.visible = !known; }
    });
    else obstacles.forEach(function (ob) { if (ob.ghost) ob.ghost.visible = false; });
    // For tests: hidden obstacles drawn as known now; the first moving obstacle's drawn x, y.
    body.dataset.viewRevealed = String(obstacles.filter(function (ob) { return ob.hidden && ob.mesh.visible; }).length);
    var mk = obstacles.findIndex(function (ob) { return ob.velocity.lengthSq() > 0; });
    if (mk >= 0) body.dataset.viewMoving = [mk, obstacles[mk].mesh.position.x, obstacles[mk].mesh.position.y].join(',');
    clock.textContent = 't = ' + now.toFixed(1) + ' s / ' + tEnd.toFixed(1) + ' s';
    slider.value = tEnd > 0 ? Math.round(1000 * now / tEnd) : 0;
    body.dataset.viewTime = String(now);
  }

  // ---------------------------------------------------------------- panel and controls
  function esc(s) { var d = document.createElement('div'); d.textContent = s; return d.innerHTML; }
  function num(x, unit, digits) { return x === null || x === undefined ? '&ndash;' : (+x).toFixed(digits) + (unit ? ' ' + unit : ''); }
  var panel = document.getElementById('panel');
  var nHidden = scene.obstacles.filter(function (o) { return o.hidden; }).length;
  var nMoving = scene.obstacles.filter(function (o) { return o.velocity.some(function (v) { return v !== 0; }); }).length;
  var html = '<h1 title="' + esc(scene.scenario).replace(/"/g, '&quot;') + '">' + esc(scene.scenario || '(unnamed scenario)') + '</h1><div class="sub">' + esc(scene.model) + ', ' +
    dim + '-D, ' + scene.obstacles.length + ' obstacle' + (scene.obstacles.length === 1 ? '' : 's') +
    (nHidden ? ' (' + nHidden + ' hidden)' : '') + (nMoving ? ' (' + nMoving + ' moving)' : '') +
    (scene.vehicle_radius > 0 ? ', vehicle radius ' + scene.vehicle_radius + ' m' : '') +
    (dim === 3 ? '<br>' + esc(scene.z_label) : '') + '</div>';
  tracks.forEach(function (tr) {
    var o = tr.overlay, ok = o.status === 'success' || o.status === 'goal_reached';
    html += '<div class="overlay" data-color="' + tr.color + '"><div class="name"><span class="swatch" style="background:' +
      tr.color + '"></span>' + esc(o.label) + '</div><table>' +
      (o.scenario !== scene.scenario ? '<tr><td>scenario</td><td>' + esc(o.scenario) + ' (another name)</td></tr>' : '') +
      '<tr><td>' + (o.kind === 'run' ? 'run' : 'result') + '</td><td class="status-' + (ok ? esc(o.status) : 'other') + '">' +
      esc(o.status) + '</td></tr>' +
      (o.kind === 'run' ? '<tr><td>plant</td><td>' + esc(o.plant) + '</td></tr>'
        : '<tr><td>cost</td><td>' + (o.t.length ? num(o.cost, '', 3) : '&ndash; (no path)') + '</td></tr>') +
      '<tr><td>path length</td><td>' + (o.t.length ? num(o.path_length, 'm', 3) : '&ndash;') + '</td></tr>' +
      '<tr><td>planning time</td><td>' + (o.planning_time_s >= 1 ? num(o.planning_time_s, 's', 2) : num(o.planning_time_s * 1000, 'ms', 1)) +
      (o.kind === 'run' ? ' (' + o.replans.length + ' replans)' : '') + '</td></tr></table></div>';
  });
  if (!tracks.length) html += '<div class="overlay">No result or run given: the scenario only.</div>';
  html += '<div class="key"><div><i style="background:#222"></i>start</div>' +
    '<div><i style="background:#2ca02c;opacity:.6"></i>goal region (radius ' + scene.goal.radius + ' m)</div>' +
    (scene.obstacles.some(function (o) { return o.type !== 'heightmap'; }) ? '<div><i style="background:#8a9bb0"></i>obstacle</div>' : '') +
    (scene.obstacles.some(function (o) { return o.type === 'heightmap'; }) ? '<div><i style="background:linear-gradient(#d9c9a3,#6b5a3e)"></i>terrain (heightmap)</div>' : '') +
    (nMoving ? '<div><i style="background:#9c86c4"></i>moving obstacle (runs: moves with t)</div>' : '') +
    (nHidden ? '<div><i style="border:1px solid #8a9bb0;box-sizing:border-box"></i>hidden obstacle, not sensed yet</div>' : '') +
    (runs.length ? '<div><i style="background:#ffb27f;border-radius:2px;height:5px"></i>planned horizon at t (lighter)</div>' : '') +
    (boundsFinite ? '<div><i style="border:1px solid #5a6573;border-radius:0;box-sizing:border-box"></i>state bounds</div>' : '') +
    '</div><div class="hint">Drag: orbit &middot; wheel: zoom &middot; right-drag: pan</div>';
  panel.innerHTML = html;

  var bar = document.createElement('div');
  bar.id = 'controls';
  bar.innerHTML = '<button id="play" type="button">&#9654; Play</button><input id="time" type="range" min="0" max="1000" value="0">' +
    '<select id="speed"></select><span class="clock" id="clock"></span>';
  body.appendChild(bar);
  var slider = document.getElementById('time'), clock = document.getElementById('clock'),
    play = document.getElementById('play'), speed = document.getElementById('speed');
  var speeds = [0.5, 1, 2, 5, 10, 20, 50, 100], best = 1;
  speeds.forEach(function (s) {
    speed.insertAdjacentHTML('beforeend', '<option value="' + s + '">&times;' + s + '</option>');
    if (Math.abs(Math.log(tEnd / 15 / s)) < Math.abs(Math.log(tEnd / 15 / best))) best = s;  // ~15 s playback
  });
  speed.value = String(best);
  if (!(tEnd > 0)) { play.disabled = true; slider.disabled = true; }

  var playing = false, last = 0;
  function frame(ts) {
    if (!playing) return;
    var dt = last ? (ts - last) / 1000 : 0;
    last = ts;
    setTime(now + dt * Number(speed.value));
    render();
    if (now >= tEnd) { playing = false; play.innerHTML = '&#9654; Play'; return; }
    requestAnimationFrame(frame);
  }
  play.addEventListener('click', function () {
    playing = !playing;
    play.innerHTML = playing ? '&#10074;&#10074; Pause' : '&#9654; Play';
    if (playing) { if (now >= tEnd) setTime(0); last = 0; requestAnimationFrame(frame); }
  });
  slider.addEventListener('input', function () { setTime(tEnd * slider.value / 1000); render(); });

  // ---------------------------------------------------------------- framing and drawing
  function frameAll() {
    var center = box.getCenter(new THREE.Vector3());
    var dir = dim === 2 ? new THREE.Vector3(0, -1e-3, 1) : new THREE.Vector3(-0.55, -1.0, 0.8);
    dir.normalize();
    if (dim === 2) center.z = 0;
    // The camera's axes for this direction; then the least distance D from the centre at which every
    // corner of the scene's box projects inside the view (|u| <= (D - w) tan(fov / 2), w the
    // corner's offset towards the camera), plus a small margin.
    camera.position.copy(center).add(dir);
    camera.lookAt(center);
    camera.updateMatrixWorld();
    var right = new THREE.Vector3().setFromMatrixColumn(camera.matrixWorld, 0);
    var up = new THREE.Vector3().setFromMatrixColumn(camera.matrixWorld, 1);
    var tv = Math.tan(camera.fov * Math.PI / 360), th = tv * camera.aspect, dist = 0;
    var lo = [Infinity, Infinity], hi = [-Infinity, -Infinity];
    items.forEach(function (it) {  // centre the view on the items' extent across and up the screen
      var p = it.c.clone().sub(center), u = p.dot(right), v = p.dot(up);
      lo = [Math.min(lo[0], u - it.r), Math.min(lo[1], v - it.r)];
      hi = [Math.max(hi[0], u + it.r), Math.max(hi[1], v + it.r)];
    });
    if (items.length) center.addScaledVector(right, (lo[0] + hi[0]) / 2).addScaledVector(up, (lo[1] + hi[1]) / 2);
    items.forEach(function (it) {
      var p = it.c.clone().sub(center), w = p.dot(dir) + it.r;
      dist = Math.max(dist, (Math.abs(p.dot(right)) + it.r) / th + w, (Math.abs(p.dot(up)) + it.r) / tv + w);
    });
    dist = 1.1 * Math.max(dist, 1e-3 * L);
    camera.position.copy(center).addScaledVector(dir, dist);
    camera.near = dist * 1e-3; camera.far = dist * 50;
    camera.updateProjectionMatrix();
    controls.target.copy(center);
    controls.update();
  }
  function rect(el) { var r = el.getBoundingClientRect(); return [r.left, r.top, r.width, r.height].map(Math.round).join(','); }
  function resize() {
    var w = Math.max(host.clientWidth, 1), h = Math.max(host.clientHeight, 1);
    renderer.setSize(w, h, false);  // the canvas fills #view by CSS; this sets its drawing buffer
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    body.dataset.viewCanvas = rect(renderer.domElement);  // for tests: where the 3-D view lies
  }
  var frames = 0;
  function render() { renderer.render(world, camera); body.dataset.viewFrames = String(++frames); }
  controls.addEventListener('change', render);
  var userMoved = false;  // re-frame on a resize until the user moves the camera
  controls.addEventListener('start', function () { userMoved = true; });
  function onResize() { resize(); if (!userMoved) frameAll(); render(); }
  if (window.ResizeObserver) new ResizeObserver(onResize).observe(host);
  window.addEventListener('resize', onResize);

  resize();
  frameAll();
  // The time at load: #t=SECONDS or #t=end in the page's address (default: the end, every path drawn).
  var m = /(?:^#|&)t=(end|[0-9.eE+-]+)/.exec(location.hash);
  var t0 = m && m[1] !== 'end' ? Number(m[1]) : tEnd;
  setTime(isFinite(t0) ? t0 : tEnd);
  render();

  // For tests: the path colours in legend order, the horizons per overlay.
  body.dataset.viewPathColors = tracks.map(function (t) { return t.color; }).join(',');
  body.dataset.viewHorizons = tracks.map(function (t) { return t.horizons.length; }).join(',');
  var gl = renderer.getContext();
  var err = gl.getError();
  if (err !== gl.NO_ERROR) fail('WebGL error ' + err + ' after the first frame');
  if (!body.dataset.viewErrors) body.dataset.viewStatus = 'ready';
})();
