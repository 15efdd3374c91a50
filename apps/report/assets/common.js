// Shared by both pages: the embedded data, base64 streams, URL hash options, tables, chart
// helpers (reference lines, time cursor, error bars) and the status element.
(function () {
  'use strict';
  SC.data = JSON.parse(document.getElementById('sc-data').textContent);
  SC.palette = ['#1f77b4', '#ff7f0e', '#2ca02c', '#9467bd', '#8c564b', '#e377c2', '#17becf',
                '#bcbd22', '#7f7f7f', '#aec7e8', '#ffbb78', '#98df8a'];

  function base64Bytes(text) {
    if (Uint8Array.fromBase64) return Uint8Array.fromBase64(text);  // native, where there is one
    var bin = atob(text), bytes = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
    return bytes;
  }

  // A typed array from a replay stream {type, count, data}; data: base64, or an array of base64
  // chunks of whole 3-byte groups (the episode page's late streams).
  SC.decode = function (stream) {
    if (!stream) return null;
    var bytes;
    if (typeof stream.data === 'string') {
      bytes = base64Bytes(stream.data);
    } else {
      var parts = stream.data.map(base64Bytes), size = 0, at = 0;
      parts.forEach(function (p) { size += p.length; });
      bytes = new Uint8Array(size);
      parts.forEach(function (p) { bytes.set(p, at); at += p.length; });
    }
    var T = {f32: Float32Array, u8: Uint8Array, i16: Int16Array, u16: Uint16Array,
             u32: Uint32Array}[stream.type];
    if (!T) throw new Error('unknown stream type ' + stream.type);
    var a = new T(bytes.buffer);
    if (a.length !== stream.count) throw new Error('stream length ' + a.length + ' != ' + stream.count);
    return a;
  };

  // #t=5&camera=top&hide=cloud,regions → {t: '5', camera: 'top', hide: 'cloud,regions'}
  SC.hash = function () {
    var out = {};
    location.hash.replace(/^#/, '').split('&').forEach(function (kv) {
      if (!kv) return;
      var i = kv.indexOf('=');
      out[decodeURIComponent(i < 0 ? kv : kv.slice(0, i))] = i < 0 ? '' : decodeURIComponent(kv.slice(i + 1));
    });
    return out;
  };

  SC.fmt = function (v, digits) {
    if (v === null || v === undefined || (typeof v === 'number' && !isFinite(v))) return 'n/a';
    if (typeof v === 'boolean') return v ? 'yes' : 'no';
    if (typeof v !== 'number') return String(v);
    return Number.isInteger(v) ? String(v) : v.toFixed(digits === undefined ? 3 : digits);
  };

  SC.el = function (tag, attrs, text) {
    var e = document.createElement(tag);
    Object.keys(attrs || {}).forEach(function (k) { e.setAttribute(k, attrs[k]); });
    if (text !== undefined) e.textContent = text;
    return e;
  };

  // rows: arrays of cells; a cell is text or {text, cls, href}.
  SC.table = function (head, rows, cls) {
    var t = SC.el('table', {class: 'sc ' + (cls || '')}), tr = SC.el('tr');
    head.forEach(function (h, i) { tr.appendChild(SC.el('th', i === 0 ? {class: 'l'} : {}, h)); });
    t.appendChild(tr);
    rows.forEach(function (r) {
      var row = SC.el('tr');
      r.forEach(function (c, i) {
        var cell = typeof c === 'object' && c !== null ? c : {text: c};
        var td = SC.el('td', {class: (i === 0 ? 'l ' : '') + (cell.cls || '')});
        if (cell.href) td.appendChild(SC.el('a', {href: cell.href}, cell.text));
        else td.textContent = cell.text;
        row.appendChild(td);
      });
      t.appendChild(row);
    });
    return t;
  };

  // Plugin: horizontal/vertical reference lines, a time cursor and error bars, from
  // options.plugins.sc = {h: [{y, color, label}], v: [{x, color, label}], cursor: x,
  // errorBars: [[lo, hi], ...] (for dataset 0)}.
  var overlay = {
    id: 'sc',
    afterDatasetsDraw: function (chart, args, o) {
      var ctx = chart.ctx, a = chart.chartArea, xs = chart.scales.x, ys = chart.scales.y;
      ctx.save();
      ctx.lineWidth = 1.2;
      (o.h || []).forEach(function (l) {
        var y = ys.getPixelForValue(l.y);
        if (y < a.top || y > a.bottom) return;
        ctx.strokeStyle = l.color; ctx.setLineDash([5, 4]);
        ctx.beginPath(); ctx.moveTo(a.left, y); ctx.lineTo(a.right, y); ctx.stroke();
        ctx.setLineDash([]); ctx.fillStyle = l.color; ctx.font = '10px sans-serif';
        ctx.fillText(l.label || '', a.left + 4, y - 3);
      });
      (o.v || []).concat(o.cursor === undefined ? [] : [{x: o.cursor, color: '#000'}]).forEach(function (l) {
        var x = xs.getPixelForValue(l.x);
        if (x < a.left || x > a.right) return;
        ctx.strokeStyle = l.color; ctx.setLineDash(l.label ? [5, 4] : []);
        ctx.beginPath(); ctx.moveTo(x, a.top); ctx.lineTo(x, a.bottom); ctx.stroke();
        ctx.setLineDash([]);
        if (l.label) { ctx.fillStyle = l.color; ctx.font = '10px sans-serif'; ctx.fillText(l.label, x + 3, a.top + 10); }
      });
      if (o.errorBars) {
        var meta = chart.getDatasetMeta(0);
        ctx.strokeStyle = '#222';
        o.errorBars.forEach(function (b, i) {
          if (!b || b[0] === null || b[1] === null || !meta.data[i]) return;
          var x = meta.data[i].x, lo = ys.getPixelForValue(b[0]), hi = ys.getPixelForValue(b[1]);
          ctx.beginPath(); ctx.moveTo(x, lo); ctx.lineTo(x, hi);
          ctx.moveTo(x - 6, lo); ctx.lineTo(x + 6, lo); ctx.moveTo(x - 6, hi); ctx.lineTo(x + 6, hi);
          ctx.stroke();
        });
      }
      ctx.restore();
    }
  };
  // Chart.js is set up on first use: the episode page loads it after its first frame. `id`: an
  // element id or the canvas itself.
  var chartReady = false;
  SC.chart = function (id, config) {
    if (!chartReady) {
      Chart.register(overlay);
      Chart.defaults.animation = false;
      Chart.defaults.font.size = 11;
      Chart.defaults.maintainAspectRatio = false;
      chartReady = true;
    }
    return new Chart(typeof id === 'string' ? document.getElementById(id) : id, config);
  };

  // True when the canvas (2-D) has more than one colour: a chart was drawn on it.
  SC.canvasDrawn = function (canvas) {
    var c = canvas.getContext('2d'), d = c.getImageData(0, 0, canvas.width, canvas.height).data;
    for (var i = 4; i < d.length; i += 4 * 7) {
      if (d[i] !== d[0] || d[i + 1] !== d[1] || d[i + 2] !== d[2] || d[i + 3] !== d[3]) return true;
    }
    return false;
  };

  // The status element the browser test reads: "ok key=value ..." or "error ...".
  SC.finish = function (fields, problems) {
    var s = document.getElementById('sc-status'), bad = (problems || []).concat(SC.errors);
    var text = Object.keys(fields).map(function (k) { return k + '=' + fields[k]; }).join(' ');
    s.setAttribute('data-state', bad.length ? 'error' : 'ok');
    s.textContent = (bad.length ? 'error ' : 'ok ') + text + ' errors=' + SC.errors.length +
        ' warnings=' + SC.warnings.length + (bad.length ? '\n' + bad.join('\n') : '') +
        (SC.warnings.length ? '\nwarnings:\n' + SC.warnings.join('\n') : '');
  };
  SC.fail = function (e) {
    SC.errors.push(String(e && e.stack || e));
    SC.finish({});
  };
})();
