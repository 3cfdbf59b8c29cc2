// semexp's map viewer (schemas/viewer.md): each run's fused map as instanced voxel cubes, the map
// after any iteration from the run's state changes, a voxel's label history on a click, and two
// runs side by side under one camera. Plain three.js r111 (Debian's libjs-three) and its
// OrbitControls; the data files are scripts (a page opened from disk may not fetch).
/* global THREE */
var semexpViewer = (function () {
  'use strict';
  var runs = {};        // id -> decoded run data
  var expecting = null; // the run id the next data script belongs to
  var onHistory = {};   // id -> callbacks waiting for its history script
  var view = {
    panels: [], camera: null, mode: 'class', iteration: 0, hidden: {}, lighting: true,
    maxIteration: 0
  };

  function decode(text, Type) {
    var bin = atob(text);
    var bytes = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
    return new Type(bytes.buffer);
  }

  // Called by the page before each data script, then by the script itself.
  function expect(id) { expecting = id; }
  function map(d) {
    var r = {
      id: expecting, resolution: d.resolution, classes: {}, unlabelled: d.unlabelled,
      keys: decode(d.voxels, Uint16Array), evVoxel: decode(d.events.voxel, Uint32Array),
      evIteration: decode(d.events.iteration, Uint16Array),
      evState: decode(d.events.state, Uint8Array),
      framePosition: decode(d.frames.position, Float32Array),
      frameIteration: decode(d.frames.iteration, Uint16Array),
      truth: d.truth ? decode(d.truth, Uint8Array) : null, history: null
    };
    d.classes.forEach(function (c) { r.classes[c[0]] = { name: c[1], color: c[2] }; });
    r.voxels = r.keys.length / 3;
    r.lastIteration = r.evIteration.length ? r.evIteration[r.evIteration.length - 1] : 0;
    runs[expecting] = r;
  }
  function history(d) {
    var r = runs[expecting];
    r.history = { begin: decode(d.begin, Uint32Array), rows: decode(d.rows, Uint8Array) };
    (onHistory[expecting] || []).forEach(function (f) { f(); });
    delete onHistory[expecting];
  }

  // The voxel's centre in the world frame (OctoMap keys: 2^15 is the origin's cell).
  function centre(r, v) {
    return [0, 1, 2].map(function (a) { return (r.keys[3 * v + a] - 32768 + 0.5) * r.resolution; });
  }

  // Per voxel state after `iteration`: label, confidence step (/20), visits, occupied.
  function stateAfter(r, iteration) {
    var s = new Uint8Array(4 * r.voxels);
    for (var e = 0; e < r.evVoxel.length && r.evIteration[e] <= iteration; ++e) {
      var v = r.evVoxel[e];
      for (var k = 0; k < 4; ++k) s[4 * v + k] = r.evState[4 * e + k];
    }
    return s;
  }

  var ramp = ['#440154', '#482878', '#3e4989', '#31688e', '#26828e', '#1f9e89', '#35b779',
              '#6ece58', '#b5de2b', '#fde725'];
  // The colour buckets of a mode: [{key, name, color}], and a voxel's bucket key.
  function buckets(r, mode) {
    if (mode === 'class') {
      var out = [{ key: 0, name: 'unlabelled', color: r.unlabelled }];
      Object.keys(r.classes).forEach(function (id) {
        out.push({ key: +id, name: r.classes[id].name, color: r.classes[id].color });
      });
      return out;
    }
    if (mode === 'confidence') {
      return ramp.map(function (c, i) {
        return { key: i, name: (i / 10).toFixed(1) + '–' + ((i + 1) / 10).toFixed(1), color: c };
      });
    }
    if (mode === 'visits') {
      return ['0', '1', '2', '3', '4', '5–9', '10+'].map(function (n, i) {
        return { key: i, name: n + ' visits', color: ramp[Math.round(i * 1.5)] };
      });
    }
    return [{ key: 0, name: 'right class', color: '#1a9850' },
            { key: 1, name: 'wrong class', color: '#d73027' },
            { key: 2, name: 'unlabelled', color: r.unlabelled },
            { key: 3, name: 'not on an object', color: '#8fa8c8' }];
  }
  function bucketOf(r, s, v, mode) {
    var label = s[4 * v];
    if (mode === 'class') return r.classes[label] ? label : 0;
    if (mode === 'confidence') return Math.min(9, Math.floor(s[4 * v + 1] / 2));
    if (mode === 'visits') {
      var n = s[4 * v + 2];
      return n < 5 ? n : (n < 10 ? 5 : 6);
    }
    if (label === 0) return 2;
    if (!r.truth || (r.truth[2 * v] === 0 && r.truth[2 * v + 1] === 0)) return 3;
    return r.truth[2 * v] === label || r.truth[2 * v + 1] === label ? 0 : 1;
  }

  function makeMaterial(color) {
    return view.lighting ? new THREE.MeshLambertMaterial({ color: color })
                         : new THREE.MeshBasicMaterial({ color: color });
  }

  // One panel: a canvas, its scene with one instanced mesh per colour bucket, the flown path.
  function Panel(container, id) {
    this.run = runs[id];
    this.id = id;
    this.renderer = new THREE.WebGLRenderer({ antialias: !!view.lighting });
    this.renderer.setPixelRatio(1);
    this.renderer.setClearColor(0xffffff);
    container.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.add(new THREE.AmbientLight(0xffffff, 0.55));
    var sun = new THREE.DirectionalLight(0xffffff, 0.6);
    sun.position.set(0.4, 0.6, 1.0);
    this.scene.add(sun);
    this.meshes = [];
    this.path = null;
  }
  Panel.prototype.build = function () {
    var r = this.run;
    var self = this;
    this.meshes.forEach(function (m) { self.scene.remove(m); });
    this.meshes = [];
    var s = r.resolution * 0.96;
    var box = new THREE.BoxBufferGeometry(s, s, s);
    this.state = stateAfter(r, view.iteration);
    var list = buckets(r, view.mode);
    var byKey = {};
    list.forEach(function (b) {
      // A geometry of its own: r111 keeps the instance attribute bound per geometry and program,
      // so meshes sharing one would all draw the first one's instances.
      var mesh = new THREE.InstancedMesh(box.clone(), makeMaterial(b.color), r.voxels);
      mesh.count = 0;
      mesh.frustumCulled = false;  // its bounds are one box's, not its instances'
      mesh.userData = { bucket: b, voxelOf: [] };
      byKey[b.key] = mesh;
      self.meshes.push(mesh);
      self.scene.add(mesh);
    });
    var m4 = new THREE.Matrix4();
    var drawn = 0;
    for (var v = 0; v < r.voxels; ++v) {
      if (this.state[4 * v + 3] === 0) continue;
      var key = bucketOf(r, this.state, v, view.mode);
      if (view.mode === 'class' && view.hidden[key]) continue;
      var mesh = byKey[key];
      var c = centre(r, v);
      m4.makeTranslation(c[0], c[1], c[2]);
      mesh.setMatrixAt(mesh.count, m4);
      mesh.userData.voxelOf[mesh.count] = v;
      mesh.count += 1;
      drawn += 1;
    }
    this.meshes.forEach(function (m) { m.instanceMatrix.needsUpdate = true; });
    this.drawn = drawn;
    this.buildPath();
  };
  Panel.prototype.buildPath = function () {
    if (this.path) this.scene.remove(this.path);
    var r = this.run;
    var points = [];
    for (var f = 0; f < r.frameIteration.length && r.frameIteration[f] <= view.iteration; ++f) {
      points.push(new THREE.Vector3(r.framePosition[3 * f], r.framePosition[3 * f + 1],
                                    r.framePosition[3 * f + 2]));
    }
    var geometry = new THREE.BufferGeometry().setFromPoints(points);
    this.path = new THREE.Group();
    this.path.add(new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: 0x141414 })));
    this.path.add(new THREE.Points(geometry, new THREE.PointsMaterial({ color: 0xe61e1e, size: 4,
                                                                        sizeAttenuation: false })));
    this.scene.add(this.path);
  };
  Panel.prototype.resize = function (width, height) {
    this.renderer.setSize(width, height);
  };
  Panel.prototype.render = function () { this.renderer.render(this.scene, view.camera); };
  // The voxel drawn at canvas pixel (x, y), or -1.
  Panel.prototype.pick = function (x, y) {
    var canvas = this.renderer.domElement;
    var ndc = new THREE.Vector2(2 * x / canvas.clientWidth - 1, 1 - 2 * y / canvas.clientHeight);
    var ray = new THREE.Raycaster();
    ray.setFromCamera(ndc, view.camera);
    var hits = ray.intersectObjects(this.meshes.filter(function (m) { return m.count > 0; }));
    if (!hits.length || hits[0].instanceId === undefined) return -1;
    return hits[0].object.userData.voxelOf[hits[0].instanceId];
  };

  function renderAll() { view.panels.forEach(function (p) { p.render(); }); }
  function rebuild() {
    view.panels.forEach(function (p) { p.build(); });
    var counts = document.getElementById('drawn-count');
    counts.textContent = view.panels.map(function (p) { return p.drawn; }).join(' | ');
    document.getElementById('iteration-value').textContent = view.iteration;
    legend();
    renderAll();
  }

  function legend() {
    var div = document.getElementById('legend');
    div.innerHTML = '';
    var r = view.panels[0].run;
    buckets(r, view.mode).forEach(function (b) {
      var used = view.panels.some(function (p) {
        for (var v = 0; v < p.run.voxels; ++v) {
          if (p.state[4 * v + 3] && bucketOf(p.run, p.state, v, view.mode) === b.key) return true;
        }
        return false;
      });
      if (!used) return;
      var label = document.createElement('label');
      label.className = 'entry';
      var box = document.createElement('input');
      box.type = 'checkbox';
      box.checked = !(view.mode === 'class' && view.hidden[b.key]);
      box.disabled = view.mode !== 'class';
      box.onchange = function () { view.hidden[b.key] = !box.checked; rebuild(); };
      var swatch = document.createElement('span');
      swatch.className = 'swatch';
      swatch.style.background = b.color;
      label.appendChild(box);
      label.appendChild(swatch);
      label.appendChild(document.createTextNode(b.name));
      div.appendChild(label);
    });
  }

  function withHistory(id, fn) {
    if (runs[id].history) return fn();
    (onHistory[id] = onHistory[id] || []).push(fn);
    if (onHistory[id].length > 1) return;
    var script = document.createElement('script');
    script.src = document.querySelector('[data-history="' + id + '"]').getAttribute('data-src');
    expect(id);
    document.body.appendChild(script);
  }

  // The rows semexp-audit voxel prints, from the history file: frame, iteration, camera
  // distance, observed and fused class and confidence, visits; flips marked.
  function showHistory(panel, v) {
    var r = panel.run;
    withHistory(panel.id, function () {
      var h = r.history;
      var c = centre(r, v);
      var k = [r.keys[3 * v], r.keys[3 * v + 1], r.keys[3 * v + 2]];
      var name = function (label) { return label ? (r.classes[label] || { name: label - 1 }).name : '–'; };
      var conf = function (b) { return b ? ((b - 1) / 254).toFixed(2) : '–'; };
      var out = document.getElementById('history');
      var rows = [];
      var prev = 0;
      for (var i = h.begin[v]; i < h.begin[v + 1]; ++i) {
        var row = h.rows.subarray(8 * i, 8 * i + 8);
        var f = row[0] | (row[1] << 8);
        var d = Math.hypot(r.framePosition[3 * f] - c[0], r.framePosition[3 * f + 1] - c[1],
                           r.framePosition[3 * f + 2] - c[2]);
        var flip = prev !== 0 && row[4] !== 0 && row[4] !== prev;
        if (row[4] !== 0) prev = row[4];
        rows.push({ frame: f, iteration: r.frameIteration[f], distance: d, observed: row[2],
                    observedConf: row[3], fused: row[4], fusedConf: row[5], visits: row[6],
                    flip: flip });
      }
      var html = '<h3 id="picked-key">voxel ' + k.join(',') + ' of ' + panel.id + ' (' +
          c.map(function (x) { return x.toFixed(3); }).join(', ') + ' m): ' + rows.length +
          ' updates</h3>';
      html += '<canvas id="history-plot" width="640" height="120"></canvas>';
      html += '<table id="history-table"><tr><th>frame</th><th>iteration</th><th>distance (m)</th>' +
              '<th>observed</th><th>conf</th><th>fused</th><th>conf</th><th>visits</th><th></th></tr>';
      rows.forEach(function (x) {
        html += '<tr class="' + (x.flip ? 'flip' : '') + '"><td>' + x.frame + '</td><td>' +
                x.iteration + '</td><td>' + x.distance.toFixed(2) + '</td><td>' + name(x.observed) +
                '</td><td>' + conf(x.observedConf) + '</td><td>' + name(x.fused) + '</td><td>' +
                conf(x.fusedConf) + '</td><td>' + x.visits + '</td><td>' + (x.flip ? 'flip' : '') +
                '</td></tr>';
      });
      out.innerHTML = html + '</table>';
      plotHistory(rows, r);
    });
  }
  function plotHistory(rows, r) {
    var canvas = document.getElementById('history-plot');
    var g = canvas.getContext('2d');
    g.fillStyle = '#fff';
    g.fillRect(0, 0, canvas.width, canvas.height);
    g.strokeStyle = '#ccc';
    g.strokeRect(0.5, 0.5, canvas.width - 1, canvas.height - 1);
    if (!rows.length) return;
    rows.forEach(function (x, i) {
      var px = 10 + (canvas.width - 20) * (rows.length > 1 ? i / (rows.length - 1) : 0.5);
      var py = canvas.height - 10 - (canvas.height - 20) * (x.fusedConf ? (x.fusedConf - 1) / 254 : 0);
      g.fillStyle = x.fused && r.classes[x.fused] ? r.classes[x.fused].color : r.unlabelled;
      g.fillRect(px - 3, py - 3, 6, 6);
      if (x.flip) { g.strokeStyle = '#000'; g.strokeRect(px - 5, py - 5, 10, 10); }
    });
  }

  function frameCamera() {
    var r = view.panels[0].run;
    var lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (var v = 0; v < r.voxels; ++v) {
      var c = centre(r, v);
      for (var a = 0; a < 3; ++a) { lo[a] = Math.min(lo[a], c[a]); hi[a] = Math.max(hi[a], c[a]); }
    }
    var mid = new THREE.Vector3((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2);
    var size = Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1);
    view.camera.up.set(0, 0, 1);
    view.camera.position.set(mid.x - 0.2 * size, mid.y - 0.9 * size, mid.z + 1.0 * size);
    view.camera.lookAt(mid);
    return mid;
  }

  function parseHash() {
    var out = {};
    location.hash.replace(/^#/, '').split('&').forEach(function (kv) {
      var p = kv.split('=');
      if (p[0]) out[decodeURIComponent(p[0])] = decodeURIComponent(p[1] || '');
    });
    return out;
  }

  // Builds the page from the runs loaded so far. Hash options: left=ID, right=ID, mode=,
  // iteration=N, lighting=flat, pick=center (click the left canvas once drawn: at its centre, or
  // the drawn voxel nearest to it).
  function start() {
    var ids = Object.keys(runs);
    var hash = parseHash();
    view.lighting = hash.lighting !== 'flat';
    ['left', 'right'].forEach(function (side) {
      var select = document.getElementById(side + '-run');
      if (side === 'right') select.add(new Option('(none)', ''));
      ids.forEach(function (id) { select.add(new Option(document.querySelector('[data-history="' + id + '"]').getAttribute('data-label'), id)); });
    });
    document.getElementById('left-run').value = hash.left && runs[hash.left] ? hash.left : ids[0];
    document.getElementById('right-run').value = hash.right && runs[hash.right] ? hash.right : '';
    document.getElementById('mode').value = hash.mode || 'class';
    view.mode = document.getElementById('mode').value;
    view.camera = new THREE.PerspectiveCamera(45, 1, 0.05, 200);
    setPanels();
    var slider = document.getElementById('iteration');
    slider.max = view.maxIteration;
    view.iteration = hash.iteration !== undefined ? Math.min(+hash.iteration, view.maxIteration)
                                                  : view.maxIteration;
    slider.value = view.iteration;
    slider.oninput = function () { view.iteration = +slider.value; rebuild(); };
    document.getElementById('mode').onchange = function (e) { view.mode = e.target.value; rebuild(); };
    document.getElementById('left-run').onchange = setPanelsAndRebuild;
    document.getElementById('right-run').onchange = setPanelsAndRebuild;
    window.addEventListener('resize', function () { layout(); renderAll(); });
    rebuild();
    document.getElementById('status').textContent = 'ready';
    // Time to the first frame: from the start of navigation to the first map drawn.
    document.getElementById('load-ms').textContent = Math.round(performance.now()) + ' ms';
    if (hash.pick === 'center') scriptedClick(view.panels[0]);
  }
  // A click as a user would make it: at the canvas centre, else at the nearest point of a grid
  // (8 px) where a voxel is drawn.
  function scriptedClick(panel) {
    var canvas = panel.renderer.domElement;
    var w = canvas.clientWidth, h = canvas.clientHeight;
    var points = [];
    for (var y = 4; y < h; y += 8) {
      for (var x = 4; x < w; x += 8) points.push([x, y]);
    }
    points.sort(function (a, b) {
      return Math.hypot(a[0] - w / 2, a[1] - h / 2) - Math.hypot(b[0] - w / 2, b[1] - h / 2);
    });
    points.unshift([w / 2, h / 2]);
    for (var i = 0; i < points.length; ++i) {
      if (panel.pick(points[i][0], points[i][1]) >= 0) return click(panel, points[i][0], points[i][1]);
    }
  }
  function click(panel, x, y) {
    var v = panel.pick(x, y);
    if (v >= 0) showHistory(panel, v);
  }
  function setPanelsAndRebuild() { setPanels(); rebuild(); }
  function setPanels() {
    var container = document.getElementById('panels');
    container.innerHTML = '';
    view.panels = [];
    var ids = [document.getElementById('left-run').value, document.getElementById('right-run').value];
    ids.filter(function (id) { return id; }).forEach(function (id) {
      var div = document.createElement('div');
      div.className = 'panel';
      container.appendChild(div);
      var panel = new Panel(div, id);
      view.panels.push(panel);
      var controls = new THREE.OrbitControls(view.camera, panel.renderer.domElement);
      controls.addEventListener('change', renderAll);
      panel.controls = controls;
      var down = null;
      panel.renderer.domElement.addEventListener('pointerdown', function (e) { down = [e.offsetX, e.offsetY]; });
      panel.renderer.domElement.addEventListener('pointerup', function (e) {
        if (down && Math.abs(e.offsetX - down[0]) + Math.abs(e.offsetY - down[1]) < 4) click(panel, e.offsetX, e.offsetY);
      });
    });
    view.maxIteration = Math.max.apply(null, view.panels.map(function (p) { return p.run.lastIteration; }));
    layout();
    var target = frameCamera();
    view.panels.forEach(function (p) { p.controls.target.copy(target); p.controls.update(); });
  }
  function layout() {
    var width = Math.floor((document.getElementById('panels').clientWidth - 8) / view.panels.length);
    var height = Math.max(320, Math.floor(window.innerHeight * 0.62));
    view.camera.aspect = width / height;
    view.camera.updateProjectionMatrix();
    view.panels.forEach(function (p) { p.resize(width, height); });
  }

  return { expect: expect, map: map, history: history, start: start, runs: runs };
})();
