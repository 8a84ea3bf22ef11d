// proca's 3D view: draws window.PROCA_VIEW (view-data.js) with three.js.
// Once it has drawn, <body> carries data-points, data-cameras and
// data-queries (the counts drawn), or data-error when it could not draw.
(function () {
  'use strict';
  var body = document.body;
  function fail(message) {
    body.setAttribute('data-error', message);
    document.getElementById('status').textContent = message;
  }
  if (typeof THREE === 'undefined' || !THREE.OrbitControls) return fail('three.js did not load (three.min.js, OrbitControls.js)');
  if (!window.PROCA_VIEW) return fail('view-data.js did not load');
  var meta = window.PROCA_VIEW.meta;

  // The buffers: base64 of one little-endian byte string.
  var raw = atob(window.PROCA_VIEW.data);
  var bytes = new Uint8Array(raw.length);
  for (var i = 0; i < raw.length; ++i) bytes[i] = raw.charCodeAt(i);
  function floats(b) { return new Float32Array(bytes.buffer, b.offset, b.count); }
  var points = floats(meta.buffers.points), colours = new Uint8Array(bytes.buffer, meta.buffers.colours.offset, meta.buffers.colours.count);
  var cameras = floats(meta.buffers.cameras), queries = floats(meta.buffers.queries), truth = floats(meta.buffers.truth);
  var CAMERA_FLOATS = 14;

  var renderer;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  } catch (e) {
    return fail('no WebGL: ' + e.message);
  }
  var view = document.getElementById('view');
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  view.appendChild(renderer.domElement);
  var scene = new THREE.Scene();
  scene.background = new THREE.Color(0x15181d);
  var camera = new THREE.PerspectiveCamera(55, 1, 0.05, 1e5);
  var controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.screenSpacePanning = true;
  var vertexColors = THREE.VertexColors !== undefined ? THREE.VertexColors : true;
  function setAttribute(g, name, array, size) {
    var a = new THREE.BufferAttribute(array, size, array instanceof Uint8Array);
    if (g.setAttribute) g.setAttribute(name, a); else g.addAttribute(name, a);
  }

  var CLASS_COLOURS = meta.classes.map(function (c) { return new THREE.Color(c.colour); });
  var REFERENCE_COLOUR = new THREE.Color(0x9aa7b8);

  // Height ramp for maps without colour: blue (low) to yellow (high).
  function heightColours(first, count) {
    var lo = Infinity, hi = -Infinity, k;
    for (k = 0; k < count; ++k) { var y = points[3 * (first + k) + 1]; lo = Math.min(lo, y); hi = Math.max(hi, y); }
    var out = new Uint8Array(3 * count), c = new THREE.Color();
    for (k = 0; k < count; ++k) {
      var s = hi > lo ? (points[3 * (first + k) + 1] - lo) / (hi - lo) : 0.5;
      c.setHSL(0.66 - 0.5 * s, 0.8, 0.5);
      out[3 * k] = 255 * c.r; out[3 * k + 1] = 255 * c.g; out[3 * k + 2] = 255 * c.b;
    }
    return out;
  }

  // A frustum's 8 segments (apex to 4 corners, the rim) from one camera record.
  function addFrustum(record, r, colour, position, colour_out) {
    var o = CAMERA_FLOATS * r, d = meta.frustum_m;
    var cx = record[o], cy = record[o + 1], cz = record[o + 2];
    var tx = record[o + 12] * d, ty = record[o + 13] * d;
    var corners = [[-tx, -ty], [tx, -ty], [tx, ty], [-tx, ty]].map(function (p) {
      // Camera to view: the 3x3 matrix, column-major.
      return [cx + record[o + 3] * p[0] + record[o + 6] * p[1] + record[o + 9] * d,
              cy + record[o + 4] * p[0] + record[o + 7] * p[1] + record[o + 10] * d,
              cz + record[o + 5] * p[0] + record[o + 8] * p[1] + record[o + 11] * d];
    });
    function segment(a, b) {
      position.push(a[0], a[1], a[2], b[0], b[1], b[2]);
      colour_out.push(colour.r, colour.g, colour.b, colour.r, colour.g, colour.b);
    }
    for (var k = 0; k < 4; ++k) {
      segment([cx, cy, cz], corners[k]);
      segment(corners[k], corners[(k + 1) % 4]);
    }
  }
  function lines(position, colour) {
    var g = new THREE.BufferGeometry();
    setAttribute(g, 'position', new Float32Array(position), 3);
    setAttribute(g, 'color', new Float32Array(colour), 3);
    return new THREE.LineSegments(g, new THREE.LineBasicMaterial({ vertexColors: vertexColors }));
  }

  // The layers: per map its points and its reference frustums; per group
  // its query frustums, their lines to the truth and pickable centres.
  var layers = [], drawn = { points: 0, cameras: 0, queries: 0 }, pickable = [];
  meta.maps.forEach(function (m) {
    var first = m.points[0], count = m.points[1];
    var g = new THREE.BufferGeometry();
    setAttribute(g, 'position', points.subarray(3 * first, 3 * (first + count)), 3);
    setAttribute(g, 'color', meta.colour === 'height' ? heightColours(first, count) : colours.subarray(3 * first, 3 * (first + count)), 3);
    var cloud = new THREE.Points(g, new THREE.PointsMaterial({ size: 2, sizeAttenuation: false, vertexColors: vertexColors }));
    var position = [], colour = [];
    for (var r = m.cameras[0]; r < m.cameras[0] + m.cameras[1]; ++r) addFrustum(cameras, r, REFERENCE_COLOUR, position, colour);
    var frustums = lines(position, colour);
    scene.add(cloud); scene.add(frustums);
    layers.push({ kind: 'points', slice: m.label, object: cloud });
    layers.push({ kind: 'cameras', slice: m.label, object: frustums });
    drawn.points += count;
    drawn.cameras += m.cameras[1];
  });
  meta.groups.forEach(function (grp) {
    var position = [], colour = [], link = [], link_colour = [], centres = [], ids = [];
    for (var q = grp.queries[0]; q < grp.queries[0] + grp.queries[1]; ++q) {
      var info = meta.queries[q], c = CLASS_COLOURS[info.class];
      addFrustum(queries, q, c, position, colour);
      var o = CAMERA_FLOATS * q;
      centres.push(queries[o], queries[o + 1], queries[o + 2]);
      ids.push(q);
      if (info.truth) {
        link.push(queries[o], queries[o + 1], queries[o + 2], truth[3 * q], truth[3 * q + 1], truth[3 * q + 2]);
        link_colour.push(c.r, c.g, c.b, 1, 1, 1);
      }
    }
    var object = new THREE.Group();
    object.add(lines(position, colour));
    if (link.length) object.add(lines(link, link_colour));
    var g = new THREE.BufferGeometry();
    setAttribute(g, 'position', new Float32Array(centres), 3);
    var centre_points = new THREE.Points(g, new THREE.PointsMaterial({ size: 3, sizeAttenuation: false, color: 0xffffff }));
    centre_points.userData.ids = ids;
    object.add(centre_points);
    pickable.push(centre_points);
    scene.add(object);
    layers.push({ kind: 'queries', slice: grp.slice, method: grp.method, object: object });
    drawn.queries += grp.queries[1];
  });

  // Toggles: per slice, per method, and the maps' points and cameras. The
  // page's #slice=NAME&method=NAME (each repeatable) ticks only those at
  // first, so a link or a screenshot can show one slice or one method.
  var on = { slice: {}, method: {}, kind: { points: true, cameras: true } };
  var wanted = { slice: [], method: [] };
  location.hash.replace(/^#/, '').split('&').forEach(function (kv) {
    var p = kv.split('=');
    if (p.length === 2 && wanted[p[0]]) wanted[p[0]].push(decodeURIComponent(p[1]));
  });
  function initially(kind, name) { return !wanted[kind].length || wanted[kind].indexOf(name) >= 0; }
  function refresh() {
    layers.forEach(function (l) {
      l.object.visible = on.slice[l.slice] !== false && (l.kind === 'queries' ? on.method[l.method] !== false : on.kind[l.kind]);
    });
    render();
  }
  function toggle(list, name, label, set, checked) {
    var row = document.createElement('label');
    var box = document.createElement('input');
    box.type = 'checkbox'; box.checked = checked !== false;
    set(box.checked);
    box.addEventListener('change', function () { set(box.checked); refresh(); });
    row.appendChild(box); row.appendChild(document.createTextNode(' ' + label));
    document.getElementById(list).appendChild(row);
  }
  meta.maps.forEach(function (m) {
    toggle('slices', m.label, m.label, function (v) { on.slice[m.label] = v; }, initially('slice', m.label));
  });
  var methods = [];
  meta.groups.forEach(function (g) { if (methods.indexOf(g.method) < 0) methods.push(g.method); });
  methods.forEach(function (m) {
    toggle('methods', m, m, function (v) { on.method[m] = v; }, initially('method', m));
  });
  toggle('layers', 'points', 'map points', function (v) { on.kind.points = v; });
  toggle('layers', 'cameras', 'reference cameras', function (v) { on.kind.cameras = v; });
  meta.classes.forEach(function (c) {
    var row = document.createElement('div');
    row.innerHTML = '<span class="swatch"></span>';
    row.firstChild.style.background = c.colour;
    row.appendChild(document.createTextNode(' ' + c.label));
    document.getElementById('legend').appendChild(row);
  });

  // Click a query: its name, error, inliers, its image and the reference's.
  var raycaster = new THREE.Raycaster(), mouse = new THREE.Vector2(), down = null;
  renderer.domElement.addEventListener('pointerdown', function (e) { down = [e.clientX, e.clientY]; });
  renderer.domElement.addEventListener('pointerup', function (e) {
    if (!down || Math.abs(e.clientX - down[0]) + Math.abs(e.clientY - down[1]) > 4) return;
    var rect = renderer.domElement.getBoundingClientRect();
    mouse.set(((e.clientX - rect.left) / rect.width) * 2 - 1, -((e.clientY - rect.top) / rect.height) * 2 + 1);
    raycaster.setFromCamera(mouse, camera);
    raycaster.params.Points.threshold = meta.frustum_m;
    var hits = raycaster.intersectObjects(pickable.filter(function (p) { return p.parent.visible; }));
    if (hits.length) show(hits[0].object.userData.ids[hits[0].index]);
  });
  function text(value, digits, unit) { return value === null || value === undefined ? 'unknown' : value.toFixed(digits) + unit; }
  function show(q) {
    var info = meta.queries[q], panel = document.getElementById('picked');
    panel.innerHTML = '';
    var title = document.createElement('div');
    title.className = 'name';
    title.textContent = info.name;
    panel.appendChild(title);
    [['method', info.method], ['class', meta.classes[info.class].label], ['status', info.status || 'unknown'],
     ['error', text(info.position_error_m, 3, ' m') + ', ' + text(info.rotation_error_deg, 2, '°')],
     ['inliers', info.inliers < 0 ? 'unknown' : String(info.inliers)], ['retrieved', info.reference || 'unknown']]
      .forEach(function (kv) {
        var row = document.createElement('div');
        row.textContent = kv[0] + ': ' + kv[1];
        panel.appendChild(row);
      });
    [[info.image, 'query'], [info.reference_image, 'retrieved reference']].forEach(function (im) {
      if (!im[0]) return;
      var figure = document.createElement('figure'), img = document.createElement('img'), cap = document.createElement('figcaption');
      img.src = im[0]; cap.textContent = im[1];
      figure.appendChild(img); figure.appendChild(cap); panel.appendChild(figure);
    });
  }

  // Framing: the bounding box of the shown slices' reference cameras, seen
  // from above and behind.
  var box = new THREE.Box3();
  meta.maps.forEach(function (m) {
    if (on.slice[m.label] === false) return;
    for (var r = m.cameras[0]; r < m.cameras[0] + m.cameras[1]; ++r) {
      box.expandByPoint(new THREE.Vector3(cameras[CAMERA_FLOATS * r], cameras[CAMERA_FLOATS * r + 1], cameras[CAMERA_FLOATS * r + 2]));
    }
  });
  var centre = box.getCenter(new THREE.Vector3()), size = Math.max(box.getSize(new THREE.Vector3()).length(), 10 * meta.frustum_m);
  controls.target.copy(centre);
  camera.position.set(centre.x + 0.2 * size, centre.y + 0.6 * size, centre.z + 0.7 * size);
  camera.near = size / 1000; camera.far = size * 20; camera.updateProjectionMatrix();
  controls.update();

  // Drawn on demand (a move, a toggle, a resize), not every frame: a
  // software-rendered browser stays idle between them.
  function render() { renderer.render(scene, camera); }
  function resize() {
    var w = view.clientWidth, h = view.clientHeight;
    renderer.setSize(w, h);
    camera.aspect = w / Math.max(h, 1);
    camera.updateProjectionMatrix();
    render();
  }
  refresh();
  controls.addEventListener('change', render);
  window.addEventListener('resize', resize);
  resize();
  body.setAttribute('data-points', String(drawn.points));
  body.setAttribute('data-cameras', String(drawn.cameras));
  body.setAttribute('data-queries', String(drawn.queries));
  document.getElementById('status').textContent =
    drawn.points + ' points, ' + drawn.cameras + ' reference cameras, ' + drawn.queries + ' queries';
})();
