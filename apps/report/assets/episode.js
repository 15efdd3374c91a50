// The episode page: summary table, 3-D replay (three.js r111, world z up) and plots over time.
(function () {
  'use strict';
  var scriptStart = performance.now();
  var D = SC.data, S = null, R = D.replay, opts = SC.hash();  // S: steps, at the end of the page
  var hidden = (opts.hide || '').split(',').filter(Boolean);
  if (opts.view === 'plots') document.body.classList.add('view-plots');

  function summaryTable() {
    var s = D.summary, keys = [
      ['success', 'success'], ['contact', 'contact'], ['termination', 'termination'],
      ['time_s', 'time [s]'], ['path_length_m', 'path length [m]'],
      ['min_clearance_m', 'min clearance [m]'], ['step_p50_ms', 'step p50 [ms]'],
      ['step_p99_ms', 'step p99 [ms]'], ['solve_p50_ms', 'solve p50 [ms]'], ['steps', 'steps'],
      ['solve_failures', 'solve failures'], ['stops', 'stops'], ['stages_reached', 'stages']];
    var present = keys.filter(function (k) { return k[0] in s; });
    var cells = present.map(function (k) {
      var v = s[k[0]], bad = (k[0] === 'success' && v === false) || (k[0] === 'contact' && v === true);
      return {text: SC.fmt(v, k[0].indexOf('clearance') >= 0 ? 3 : 2), cls: bad ? 'bad' : ''};
    });
    if (s.contact_body) {
      present.push(['', 'contact pair']);
      cells.push({text: s.contact_body + ' / ' + s.contact_obstacle, cls: 'bad'});
    }
    var t = SC.table(present.map(function (k) { return k[1]; }), [cells], 'summary');
    document.getElementById('summary').appendChild(t);
  }

  // ---- replay data -------------------------------------------------------------------
  // The streams of r.late hold only tick 0's values until complete() (replay_page.h).
  function Replay(r) {
    var st = r.streams, self = this;
    this.r = r;
    this.late = r.late || {};
    this.n = r.ticks;
    this.nl = r.links.length;
    ['t', 'poses', 'carrot', 'clearance', 'contact', 'closest', 'cloud_count', 'cloud',
     'region_ticks', 'region_counts', 'region_vertices', 'region_triangles'].forEach(function (k) {
      self[k] = SC.decode(st[k]) || new Uint8Array(0);
    });
    // Prefix sums: where each tick's cloud and each stored region starts.
    this.cloudStart = new Uint32Array(this.n + 1);
    for (var i = 0; i < this.n; ++i) this.cloudStart[i + 1] = this.cloudStart[i] + this.cloud_count[i];
    var nr = this.region_ticks.length, nl = this.nl;
    this.vStart = new Uint32Array(nr * nl + 1);
    this.tStart = new Uint32Array(nr * nl + 1);
    for (var k = 0; k < nr * nl; ++k) {
      this.vStart[k + 1] = this.vStart[k] + this.region_counts[2 * k];
      this.tStart[k + 1] = this.tStart[k] + this.region_counts[2 * k + 1];
    }
    this.minTick = 0;
    for (var j = 1; j < this.n; ++j) if (this.clearance[j] < this.clearance[this.minTick]) this.minTick = j;
  }
  // Swaps the late streams' first-tick values for the whole streams (end of the page).
  Replay.prototype.complete = function () {
    var self = this;
    Object.keys(this.late).forEach(function (k) {
      var late = self.late[k], chunks = [];
      for (var c = 0; c < late.chunks; ++c) {
        var el = document.getElementById('sc-late-' + k + '-' + c);
        if (!el) throw new Error('the page has no chunk ' + c + ' of the replay stream ' + k);
        chunks.push(el.textContent);
      }
      self[k] = SC.decode({type: late.type, count: late.count, data: chunks});
    });
    this.late = {};
  };
  Replay.prototype.pending = function () { return Object.keys(this.late).length > 0; };
  Replay.prototype.hasCloud = function (i) { return 3 * this.cloudStart[i + 1] <= this.cloud.length; };
  Replay.prototype.hasRegionSet = function (k) {
    var end = (k + 1) * this.nl;
    return 3 * this.vStart[end] <= this.region_vertices.length &&
           3 * this.tStart[end] <= this.region_triangles.length;
  };
  // Index of the stored region set in force at tick i (the latest at or before), -1: none.
  Replay.prototype.regionSet = function (i) {
    var a = this.region_ticks, lo = 0, hi = a.length - 1, best = -1;
    while (lo <= hi) {
      var m = (lo + hi) >> 1;
      if (a[m] <= i) { best = m; lo = m + 1; } else hi = m - 1;
    }
    return best;
  };

  // ---- 3-D scene ---------------------------------------------------------------------
  function Viewer(rep) {
    var el = document.getElementById('viewer'), self = this;
    this.rep = rep;
    this.renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
    this.renderer.setPixelRatio(1);
    this.renderer.setSize(el.clientWidth, el.clientHeight);
    this.renderer.setClearColor(0xfbfcfe);
    el.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(45, el.clientWidth / el.clientHeight, 0.05, 500);
    this.camera.up.set(0, 0, 1);
    this.controls = new THREE.OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', function () { self.render(); });
    this.scene.add(new THREE.AmbientLight(0xffffff, 0.55));
    var sun = new THREE.DirectionalLight(0xffffff, 0.6);
    sun.position.set(3, -4, 8);
    this.scene.add(sun);
    this.layers = {};
    this.bounds = new THREE.Box3();
    this.buildGround();
    this.buildObstacles();
    this.buildReference();
    this.buildRobot();
    this.buildCloud();
    this.regionMeshes = [];
    this.regionSet = -2;
    this.linkVisible = rep.r.links.map(function () { return true; });
    this.tick = 0;
    this.cameraMode = 'follow';
  }

  Viewer.prototype.layer = function (name) {
    if (!this.layers[name]) {
      this.layers[name] = new THREE.Group();
      this.layers[name].visible = hidden.indexOf(name) < 0;
      this.scene.add(this.layers[name]);
    }
    return this.layers[name];
  };

  Viewer.prototype.buildGround = function () {
    var r = this.rep.r, box = this.bounds;
    r.obstacles.forEach(function (o) { box.expandByPoint(new THREE.Vector3().fromArray(o.center)); });
    r.reference.forEach(function (p) { box.expandByPoint(new THREE.Vector3().fromArray(p)); });
    for (var i = 0; i < this.rep.n; i += Math.max(1, Math.floor(this.rep.n / 50))) {
      box.expandByPoint(new THREE.Vector3().fromArray(this.rep.poses, 7 * i * this.rep.nl));
    }
    if (box.isEmpty()) box.set(new THREE.Vector3(-1, -1, 0), new THREE.Vector3(1, 1, 1));
    var c = box.getCenter(new THREE.Vector3()), size = box.getSize(new THREE.Vector3());
    var extent = Math.ceil(Math.max(size.x, size.y, 2) + 2);
    var grid = new THREE.GridHelper(extent, extent, 0xb8c0cc, 0xe1e5ec);
    grid.rotation.x = Math.PI / 2;
    grid.position.set(Math.round(c.x), Math.round(c.y), 0);
    this.layer('ground').add(grid);
  };

  Viewer.prototype.buildObstacles = function () {
    var g = this.layer('obstacles');
    this.obstacleMaterial = new THREE.MeshLambertMaterial({color: 0x8d99ae});
    this.closeMaterial = new THREE.MeshLambertMaterial({color: 0xd62728, emissive: 0x550000});
    var edge = new THREE.LineBasicMaterial({color: 0x4a5568});
    this.obstacles = this.rep.r.obstacles.map(function (o) {
      var geo = new THREE.BoxBufferGeometry(2 * o.half_extents[0], 2 * o.half_extents[1], 2 * o.half_extents[2]);
      var m = new THREE.Mesh(geo, this.obstacleMaterial);
      m.add(new THREE.LineSegments(new THREE.EdgesGeometry(geo), edge));
      m.rotation.z = o.yaw;
      m.position.fromArray(o.center);
      g.add(m);
      return m;
    }, this);
  };

  Viewer.prototype.buildReference = function () {
    var pts = this.rep.r.reference.map(function (p) { return new THREE.Vector3().fromArray(p); });
    if (pts.length >= 2) {
      var geo = new THREE.BufferGeometry().setFromPoints(pts);
      this.layer('reference').add(new THREE.Line(geo, new THREE.LineBasicMaterial({color: 0x2ca02c})));
    }
    this.carrot = new THREE.Mesh(new THREE.SphereBufferGeometry(0.06, 16, 12),
                                 new THREE.MeshLambertMaterial({color: 0xff7f0e}));
    this.layer('carrot').add(this.carrot);
    // Red pins: the closest approach, and every tick in contact.
    var rep = this.rep, pins = this.layer('contacts'), red = new THREE.MeshBasicMaterial({color: 0xd62728});
    var pin = function (i, radius) {
      var l = Math.max(0, rep.closest[2 * i]);
      var m = new THREE.Mesh(new THREE.SphereBufferGeometry(radius, 12, 8), red);
      m.position.fromArray(rep.poses, 7 * (i * rep.nl + l));
      pins.add(m);
    };
    if (rep.n > 0 && isFinite(rep.clearance[rep.minTick])) pin(rep.minTick, 0.05);
    for (var i = 0; i < rep.n; ++i) if (rep.contact[i]) pin(i, 0.035);
  };

  function shapeMesh(s, material) {
    var geo, m;
    if (s.kind === 'box') geo = new THREE.BoxBufferGeometry(2 * s.size[0], 2 * s.size[1], 2 * s.size[2]);
    else if (s.kind === 'sphere') geo = new THREE.SphereBufferGeometry(s.radius, 20, 14);
    else if (s.kind === 'ellipsoid') geo = new THREE.SphereBufferGeometry(1, 20, 14);
    else if (s.kind === 'cylinder' || s.kind === 'capsule') {
      geo = new THREE.CylinderBufferGeometry(s.radius, s.radius, s.length, 20);
    } else if (s.kind === 'polytope' && s.vertices.length >= 4) {
      geo = new THREE.ConvexBufferGeometry(s.vertices.map(function (v) { return new THREE.Vector3().fromArray(v); }));
    } else {
      var b = new THREE.BoxBufferGeometry(2 * s.size[0] || 0.01, 2 * s.size[1] || 0.01, 2 * s.size[2] || 0.01);
      m = new THREE.LineSegments(new THREE.EdgesGeometry(b), new THREE.LineBasicMaterial({color: material.color}));
    }
    var holder = new THREE.Group();
    if (!m) m = new THREE.Mesh(geo, material);
    if (s.kind === 'ellipsoid') m.scale.fromArray(s.size);
    if (s.kind === 'cylinder' || s.kind === 'capsule') m.rotation.x = Math.PI / 2;  // y → z axis
    holder.add(m);
    if (s.kind === 'capsule') {
      [-1, 1].forEach(function (sign) {
        var cap = new THREE.Mesh(new THREE.SphereBufferGeometry(s.radius, 20, 14), material);
        cap.position.z = sign * s.length / 2;
        holder.add(cap);
      });
    }
    holder.position.fromArray(s.origin.p);
    holder.quaternion.fromArray(s.origin.q);
    return holder;
  }

  Viewer.prototype.buildRobot = function () {
    var g = this.layer('robot');
    this.contactMaterial = new THREE.MeshLambertMaterial({color: 0xd62728, emissive: 0x660000});
    this.links = this.rep.r.links.map(function (l, i) {
      var mat = new THREE.MeshLambertMaterial({color: SC.palette[i % SC.palette.length]});
      var group = new THREE.Group();
      l.shapes.forEach(function (s) { group.add(shapeMesh(s, mat)); });
      group.userData.material = mat;
      g.add(group);
      return group;
    });
  };

  Viewer.prototype.buildCloud = function () {
    var geo = new THREE.BufferGeometry(), bound = Math.max(1, this.rep.r.cloud_bound);
    this.cloudPositions = new Float32Array(3 * bound);
    geo.setAttribute('position', new THREE.BufferAttribute(this.cloudPositions, 3));
    geo.setDrawRange(0, 0);
    this.cloud = new THREE.Points(geo, new THREE.PointsMaterial({color: 0x333333, size: 0.035}));
    this.cloud.frustumCulled = false;
    this.layer('cloud').add(this.cloud);
  };

  Viewer.prototype.setMaterial = function (group, mat) {
    group.traverse(function (o) { if (o.isMesh) o.material = mat; });
  };

  Viewer.prototype.updateRegions = function (i) {
    var rep = this.rep, set = rep.regionSet(i), layer = this.layer('regions');
    if (set >= 0 && !rep.hasRegionSet(set)) set = -1;  // not in yet: drawn once it is
    if (set === this.regionSet) return;
    this.regionSet = set;
    this.regionMeshes.forEach(function (m) { layer.remove(m); m.traverse(function (o) { if (o.geometry) o.geometry.dispose(); }); });
    this.regionMeshes = [];
    if (set < 0) return;
    var g = rep.r.grid, q = g.quantum, o = g.origin;
    for (var l = 0; l < rep.nl; ++l) {
      var k = set * rep.nl + l, v0 = rep.vStart[k], nv = rep.vStart[k + 1] - v0;
      var t0 = rep.tStart[k], nt = rep.tStart[k + 1] - t0;
      var holder = new THREE.Group();
      this.regionMeshes.push(holder);
      holder.visible = this.linkVisible[l];
      layer.add(holder);
      if (nv < 4 || nt < 4) continue;
      var pos = new Float32Array(3 * nv);
      for (var j = 0; j < 3 * nv; ++j) pos[j] = o[j % 3] + q * rep.region_vertices[3 * v0 + j];
      var geo = new THREE.BufferGeometry();
      geo.setAttribute('position', new THREE.BufferAttribute(pos, 3));
      geo.setIndex(new THREE.BufferAttribute(rep.region_triangles.slice(3 * t0, 3 * (t0 + nt)), 1));
      var color = SC.palette[l % SC.palette.length];
      holder.add(new THREE.Mesh(geo, new THREE.MeshBasicMaterial({
        color: color, transparent: true, opacity: 0.12, depthWrite: false, side: THREE.DoubleSide})));
      holder.add(new THREE.LineSegments(new THREE.EdgesGeometry(geo, 5),
                                        new THREE.LineBasicMaterial({color: color, transparent: true, opacity: 0.6})));
    }
  };

  Viewer.prototype.setTick = function (i) {
    var rep = this.rep, nl = rep.nl, t = rep.t[i];
    this.tick = i;
    for (var l = 0; l < nl; ++l) {
      var b = 7 * (i * nl + l), group = this.links[l];
      group.position.set(rep.poses[b], rep.poses[b + 1], rep.poses[b + 2]);
      group.quaternion.set(rep.poses[b + 3], rep.poses[b + 4], rep.poses[b + 5], rep.poses[b + 6]);
      var touching = rep.contact[i] && rep.closest[2 * i] === l;
      this.setMaterial(group, touching ? this.contactMaterial : group.userData.material);
    }
    var close = rep.closest[2 * i + 1];
    this.obstacles.forEach(function (m, k) {
      var o = rep.r.obstacles[k];
      m.position.set(o.center[0] + t * o.velocity[0], o.center[1] + t * o.velocity[1], o.center[2] + t * o.velocity[2]);
      m.material = k === close ? this.closeMaterial : this.obstacleMaterial;
    }, this);
    this.carrot.position.fromArray(rep.carrot, 3 * i);
    var c0 = rep.cloudStart[i], nc = rep.hasCloud(i) ? rep.cloud_count[i] : 0, g = rep.r.grid;
    for (var j = 0; j < 3 * nc; ++j) this.cloudPositions[j] = g.origin[j % 3] + g.quantum * rep.cloud[3 * c0 + j];
    this.cloud.geometry.setDrawRange(0, nc);
    this.cloud.geometry.attributes.position.needsUpdate = true;
    this.updateRegions(i);
    if (this.cameraMode === 'follow') this.setCamera('follow');
    this.render();
  };

  Viewer.prototype.setCamera = function (mode) {
    var rep = this.rep, c = this.bounds.getCenter(new THREE.Vector3()), s = this.bounds.getSize(new THREE.Vector3());
    var span = Math.max(s.x, s.y, 3), cam = this.camera, target = c.clone();
    this.cameraMode = mode;
    if (mode === 'top') {
      target.z = 0;
      cam.position.set(c.x, c.y - 0.001 * span, 1.25 * span / Math.tan(Math.PI / 8) / 2);
    } else if (mode === 'side') {
      target.z = 0.8;
      cam.position.set(c.x, c.y - 1.1 * span, 1.6);
    } else if (mode === 'follow') {
      var b = 7 * this.tick * rep.nl, x = rep.poses[b], y = rep.poses[b + 1];
      var qz = rep.poses[b + 5], qw = rep.poses[b + 6], yaw = 2 * Math.atan2(qz, qw);
      target.set(x + 1.2 * Math.cos(yaw), y + 1.2 * Math.sin(yaw), 0.7);
      cam.position.set(x - 3.2 * Math.cos(yaw), y - 3.2 * Math.sin(yaw), 3.0);
    } else {
      return;  // free: keep the user's view
    }
    this.controls.target.copy(target);
    cam.lookAt(target);
    this.controls.update();
  };

  Viewer.prototype.render = function () { this.renderer.render(this.scene, this.camera); };

  // Variance of the luminance of the drawn frame (the page's own non-blank check).
  Viewer.prototype.pixelVariance = function () {
    var gl = this.renderer.getContext(), w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    var px = new Uint8Array(4 * w * h), sum = 0, sum2 = 0, n = 0;
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    for (var i = 0; i < px.length; i += 4 * 13) {
      var y = 0.299 * px[i] + 0.587 * px[i + 1] + 0.114 * px[i + 2];
      sum += y; sum2 += y * y; ++n;
    }
    return n ? sum2 / n - (sum / n) * (sum / n) : 0;
  };

  // ---- plots -------------------------------------------------------------------------
  function series(ys) {
    var out = [];
    for (var i = 0; i < S.t.length; ++i) if (ys[i] !== null && ys[i] !== undefined) out.push({x: S.t[i], y: ys[i]});
    return out;
  }
  function lineConfig(label, color, points, extra) {
    var cfg = {type: 'line', data: {datasets: [{label: label, data: points, borderColor: color,
                                                borderWidth: 1.2, pointRadius: 0, stepped: extra.stepped || false}]},
               options: {parsing: false, normalized: true, interaction: {mode: 'nearest', intersect: false, axis: 'x'},
                         layout: {padding: {top: 0, bottom: 0}},
                         scales: {x: {type: 'linear', min: S.t[0], max: S.t[S.t.length - 1],
                                      ticks: {maxTicksLimit: 12}},
                                  y: {title: {display: !!extra.y, text: extra.y}, min: extra.min,
                                      ticks: {maxTicksLimit: 5}}},
                         plugins: {legend: {display: false},
                                   title: {display: true, text: extra.title, align: 'start', padding: {top: 0, bottom: 4}},
                                   decimation: {enabled: true, algorithm: 'min-max'}, sc: {h: extra.h || []}}}};
    (extra.more || []).forEach(function (d) { cfg.data.datasets.push(d); });
    return cfg;
  }
  function buildPlots() {
    var charts = [], margin = D.margin_m, period = D.period_ms;
    var contacts = [], minI = 0;
    for (var i = 0; i < S.t.length; ++i) {
      if (S.clearance[i] !== null && S.clearance[i] < S.clearance[minI]) minI = i;
      if (S.clearance[i] !== null && S.clearance[i] <= 0) contacts.push({x: S.t[i], y: S.clearance[i]});
    }
    var red = {type: 'scatter', label: 'closest / contact', borderColor: '#d62728', backgroundColor: '#d62728',
               pointRadius: 3, data: (S.t.length ? [{x: S.t[minI], y: S.clearance[minI]}] : []).concat(contacts)};
    var h = [{y: 0, color: '#d62728', label: 'contact'}];
    if (margin !== undefined && margin !== null) h.push({y: margin, color: '#9467bd', label: 'margin ' + margin + ' m'});
    charts.push(SC.chart('plot-clearance', lineConfig('ground-truth clearance', '#1f77b4', series(S.clearance),
                                                      {y: 'm', title: 'ground-truth clearance [m] (red: closest approach, contacts)', min: Math.min(0, S.clearance[minI] || 0), h: h, more: [red]})));
    // Log scale: sub-millisecond steps and the (much longer) period line on one plot.
    var stepCfg = lineConfig('step time', '#ff7f0e', series(S.step_ms),
        {y: 'ms (log)', title: 'step time [ms] against the control period (red)',
         h: period ? [{y: period, color: '#d62728', label: 'period ' + period.toFixed(0) + ' ms'}] : []});
    var maxStep = Math.max.apply(null, S.step_ms.filter(function (v) { return v > 0; }).concat([1e-3]));
    stepCfg.options.scales.y.type = 'logarithmic';
    stepCfg.options.scales.y.max = Math.pow(10, Math.ceil(Math.log10(Math.max(maxStep, 1.2 * (period || 0)))));
    charts.push(SC.chart('plot-step', stepCfg));
    charts.push(SC.chart('plot-iterations', lineConfig('solver iterations', '#2ca02c', series(S.iterations),
                                                       {y: '', title: 'solver iterations', min: 0})));
    var names = S.statuses;
    var statusCfg = lineConfig('solver status', '#9467bd', series(S.status), {y: '', title: 'solver status', stepped: true});
    statusCfg.options.scales.y = {min: -0.5, max: names.length - 0.5, ticks: {stepSize: 1, callback: function (v) { return names[v] || ''; }}};
    charts.push(SC.chart('plot-status', statusCfg));
    var more = S.scale ? [{label: 'speed scale', data: series(S.scale), borderColor: '#7f7f7f', borderWidth: 1,
                           pointRadius: 0, yAxisID: 'y'}] : [];
    charts.push(SC.chart('plot-stage', lineConfig('stage', '#8c564b', series(S.stage),
                                                  {y: '', title: 'stage progress (brown: stage index, grey: speed scale) — t [s]', stepped: true, min: 0, more: more})));
    return charts;
  }

  // ---- wiring ------------------------------------------------------------------------
  // main() runs where the parser reaches episode.js, before the bulky part of the page: it
  // draws the first frame from the early data and wires the controls. SC.episodeLate() runs at
  // the end of the page: whole streams, plots, self-check. P holds what the two share.
  var P = null;

  function main() {
    var marks = {}, t0 = performance.now();
    function mark(name) { var now = performance.now(); marks[name] = (now - t0).toFixed(0); t0 = now; }
    summaryTable();
    var viewer = null, rep = null, times = null;
    var slider = document.getElementById('slider'), label = document.getElementById('tlabel');
    if (R) {
      rep = new Replay(R);
      mark('decode_ms');
      viewer = new Viewer(rep);
      mark('scene_ms');
      times = rep.t;
      buildToggles(viewer);
    } else {
      document.getElementById('viewer').innerHTML =
          '<div id="no-replay">No replay.json in this episode folder: the 3-D replay needs the ' +
          'per-tick file written by <code>simulate --out</code> (README "File formats"). Plots only.</div>';
    }
    P = {marks: marks, rep: rep, viewer: viewer, charts: [], times: times,
         n: times ? times.length : 0, slider: slider, moved: false};
    var lastCursor = 0;
    function tickAt(t) {
      var lo = 0, hi = P.n - 1;
      while (lo < hi) { var m = (lo + hi + 1) >> 1; if (P.times[m] <= t + 1e-9) lo = m; else hi = m - 1; }
      return lo;
    }
    function show(i, fromPlay) {
      var n = P.n;
      if (!n) return;  // an episode without steps (or before the late data): nothing to show
      i = Math.max(0, Math.min(n - 1, i | 0));
      slider.value = i;
      label.textContent = 't = ' + P.times[i].toFixed(2) + ' s  (tick ' + i + ')' +
          (rep && rep.pending() ? '  loading the cloud and regions…' : '');
      if (viewer) viewer.setTick(i);
      var now = performance.now();
      if (!fromPlay || now - lastCursor > 150) {
        lastCursor = now;
        P.charts.forEach(function (c) { c.options.plugins.sc.cursor = P.times[i]; c.update('none'); });
      }
    }
    P.show = show;
    P.tickAt = tickAt;
    P.setRange = function () { slider.max = Math.max(0, P.n - 1); };
    P.setRange();
    slider.addEventListener('input', function () { P.moved = true; show(+slider.value); });
    wireControls(viewer, rep);
    if (viewer) {
      viewer.controls.addEventListener('start', function () { viewer.cameraMode = 'free'; P.markCamera(); });
      viewer.setCamera(opts.camera || 'follow');
      P.markCamera();
    }
    P.start = function () { return opts.tick !== undefined ? +opts.tick : (opts.t !== undefined ? tickAt(+opts.t) : 0); };
    show(P.start());
    mark('first_render_ms');
    P.firstFrame = performance.now();
    // The first animation frame after the render: the browser got to present the canvas.
    requestAnimationFrame(function () { P.firstPaint = performance.now(); });
  }

  // Play / pause, camera presets and the closest-approach jump (P.show and P.tickAt from main).
  function wireControls(viewer, rep) {
    var slider = P.slider, show = P.show, tickAt = P.tickAt;
    var playing = false, last = 0, simTime = 0, play = document.getElementById('play');
    function frame(now) {
      if (!playing) return;
      simTime += (now - last) / 1000 * +document.getElementById('speed').value;
      last = now;
      var i = tickAt(simTime);
      show(i, true);
      if (i >= P.n - 1) { toggle(); return; }
      requestAnimationFrame(frame);
    }
    function toggle() {
      playing = !playing && P.n > 1;
      play.innerHTML = playing ? '&#10074;&#10074; pause' : '&#9654; play';
      if (playing) {
        P.moved = true;
        if (+slider.value >= P.n - 1) show(0);
        simTime = P.times[+slider.value];
        last = performance.now();
        requestAnimationFrame(frame);
      }
    }
    play.addEventListener('click', toggle);
    document.addEventListener('keydown', function (e) { if (e.code === 'Space' && e.target.tagName !== 'SELECT') { e.preventDefault(); toggle(); } });
    document.querySelectorAll('[data-camera]').forEach(function (b) {
      b.addEventListener('click', function () { if (viewer) { viewer.setCamera(b.dataset.camera); viewer.render(); markCamera(); } });
    });
    function markCamera() {
      document.querySelectorAll('[data-camera]').forEach(function (b) { b.classList.toggle('on', viewer && b.dataset.camera === viewer.cameraMode); });
    }
    document.getElementById('closest').addEventListener('click', function () {
      if (rep) { P.moved = true; show(rep.minTick); return; }
      if (!S) return;  // plots only, before the late data
      var minI = 0;
      for (var i = 1; i < S.clearance.length; ++i) if (S.clearance[i] !== null && S.clearance[i] < S.clearance[minI]) minI = i;
      P.moved = true;
      show(tickAt(S.t[minI]));
    });
    P.markCamera = markCamera;
  }

  // Time of slider jumps to `count` ticks spread over the episode (URL option jumps=COUNT):
  // "median/max ms", the page's own responsiveness figure (bench/report_first_frame.sh).
  function timeJumps(count) {
    var ms = [];
    for (var k = 0; k < count && P.n; ++k) {
      var t = performance.now();
      P.show((997 * k + 13) % P.n);
      ms.push(performance.now() - t);
    }
    ms.sort(function (a, b) { return a - b; });
    return ms.length ? ms[ms.length >> 1].toFixed(1) + '/' + ms[ms.length - 1].toFixed(1) : 'n/a';
  }

  function late() {
    var rep = P.rep, viewer = P.viewer, marks = P.marks, t0 = performance.now();
    function since(t) { return (performance.now() - t).toFixed(0); }
    marks.parse_rest_ms = (t0 - P.firstFrame).toFixed(0);  // the bulky part, parsed
    S = JSON.parse(document.getElementById('sc-steps').textContent);
    if (rep) rep.complete();
    marks.streams_ms = since(t0);
    var t1 = performance.now();
    P.charts = buildPlots();
    P.charts.forEach(function (c) {
      c.options.onClick = function (e) { P.moved = true; P.show(P.tickAt(c.scales.x.getValueForPixel(e.x))); };
    });
    if (!rep) {
      P.times = S.t;
      P.n = S.t.length;
      P.setRange();
    }
    marks.plots_ms = since(t1);
    var fields = {page: 'episode', ticks: P.n, tick: 0, replay: !!R,
                  scripts_ms: scriptStart.toFixed(0), first_frame_ms: P.firstFrame.toFixed(0),
                  first_paint_ms: P.firstPaint ? P.firstPaint.toFixed(0) : 'later'};
    var t2 = performance.now(), tick = P.moved ? +P.slider.value : P.start();
    P.show(tick);  // now with the cloud, the regions and the plots' cursor
    marks.complete_render_ms = since(t2);
    fields.complete_ms = performance.now().toFixed(0);
    if (opts.jumps) {
      fields.jump_ms = timeJumps(+opts.jumps);
      P.show(tick);
    }
    fields.tick = +P.slider.value;
    Object.keys(P.marks).forEach(function (k) { fields[k] = P.marks[k]; });
    var problems = [];
    if (viewer) {
      fields.canvas_variance = viewer.pixelVariance().toFixed(1);
      var r = viewer.renderer.domElement.getBoundingClientRect();
      fields.viewer_rect = [r.left, r.top, r.width, r.height].map(Math.round).join(',');
      fields.cloud_points = rep.cloud_count[fields.tick];
      fields.region_sets = rep.region_ticks.length;
    }
    P.charts.forEach(function (c, k) { if (!SC.canvasDrawn(c.canvas)) problems.push('plot ' + k + ' is blank'); });
    fields.plots = P.charts.length;
    SC.finish(fields, problems);
  }

  SC.episodeLate = function () {
    if (!P) return;  // main() failed: the status already says why
    try { late(); } catch (e) { SC.fail(e); }
  };

  function buildToggles(viewer) {
    var layers = document.getElementById('layers'), links = document.getElementById('links');
    [['robot', 'robot'], ['obstacles', 'obstacles'], ['cloud', 'point cloud'], ['regions', 'regions'],
     ['reference', 'reference path'], ['carrot', 'carrot'], ['contacts', 'contacts / closest (red)']].forEach(function (p) {
      var box = SC.el('input', {type: 'checkbox'}), lab = SC.el('label');
      box.checked = viewer.layer(p[0]).visible;
      box.addEventListener('change', function () { viewer.layer(p[0]).visible = box.checked; viewer.render(); });
      lab.appendChild(box); lab.appendChild(document.createTextNode(' ' + p[1]));
      layers.appendChild(lab);
    });
    links.appendChild(document.createTextNode('regions of: '));
    viewer.rep.r.links.forEach(function (l, i) {
      var box = SC.el('input', {type: 'checkbox'}), lab = SC.el('label'), sw = SC.el('span', {class: 'swatch'});
      box.checked = true;
      sw.style.background = SC.palette[i % SC.palette.length];
      box.addEventListener('change', function () {
        viewer.linkVisible[i] = box.checked;
        if (viewer.regionMeshes[i]) viewer.regionMeshes[i].visible = box.checked;
        viewer.render();
      });
      lab.appendChild(box); lab.appendChild(sw); lab.appendChild(document.createTextNode(l.name));
      links.appendChild(lab);
    });
  }

  try { main(); } catch (e) { SC.fail(e); }
})();
