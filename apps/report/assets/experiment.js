// The experiment page: results with intervals, bar charts with error bars, step-time CDFs
// with the real-time line, and links to every episode's replay (failures first).
(function () {
  'use strict';
  var D = SC.data, G = D.groups;

  function name(g) {
    return g.controller + ' (' + g.backend + ')' + (g.density > 0 ? ' d=' + g.density : '');
  }
  function ci(v, lo, hi, digits) {
    return SC.fmt(v, digits) + (lo === null || hi === null ? '' : ' [' + SC.fmt(lo, digits) + ', ' + SC.fmt(hi, digits) + ']');
  }

  function resultsTable() {
    var rows = G.map(function (g) {
      var rt = g.step_p99_ms !== null && g.period_ms !== null ? g.step_p99_ms < g.period_ms : null;
      return [g.controller, g.backend, g.density > 0 ? SC.fmt(g.density, 1) : '-', g.episodes,
              {text: ci(g.success_rate, g.success_ci[0], g.success_ci[1], 2), cls: g.success_rate < 1 ? 'bad' : ''},
              {text: g.contacts, cls: g.contacts ? 'bad' : ''},
              ci(g.path_length, g.path_length_ci[0], g.path_length_ci[1], 2),
              SC.fmt(g.step_p50_ms, 2), SC.fmt(g.step_p99_ms, 2), SC.fmt(g.period_ms, 0),
              {text: rt === null ? 'n/a' : (rt ? 'yes' : 'no'), cls: rt === false ? 'bad' : ''},
              g.errors, g.step_source];
    });
    document.getElementById('table').appendChild(SC.table(
        ['controller', 'backend', 'density', 'episodes', 'success rate [95 %]', 'contacts',
         'path length [m] [95 %]', 'step p50 [ms]', 'step p99 [ms]', 'period [ms]', 'real-time',
         'errors', 'step times from'], rows));
  }

  function markdown(md) {
    var box = document.getElementById('paper'), lines = md.split('\n'), table = null;
    if (!md.trim()) { box.appendChild(SC.el('p', {class: 'muted'}, 'no table.md in this folder')); return; }
    lines.forEach(function (line) {
      var cells = line.trim().replace(/^\||\|$/g, '').split('|').map(function (c) { return c.trim(); });
      if (/^\s*\|/.test(line)) {
        if (cells.every(function (c) { return /^:?-+:?$/.test(c); })) return;
        if (!table) { table = {head: cells, rows: []}; return; }
        table.rows.push(cells);
        return;
      }
      if (table) { box.appendChild(SC.table(table.head, table.rows)); table = null; }
      if (line.trim()) box.appendChild(SC.el('p', {}, line));
    });
    if (table) box.appendChild(SC.table(table.head, table.rows));
  }

  function bars(id, title, y, values, intervals, max) {
    return SC.chart(id, {
      type: 'bar',
      data: {labels: G.map(name), datasets: [{label: title, data: values,
                                             backgroundColor: G.map(function (g, i) { return SC.palette[i % SC.palette.length]; })}]},
      options: {scales: {y: {min: 0, max: max, title: {display: true, text: y}}},
                plugins: {legend: {display: false}, title: {display: true, text: title, align: 'start'},
                          sc: {errorBars: intervals}}}});
  }

  function cdf() {
    var periods = [];
    var datasets = G.map(function (g, i) {
      if (g.period_ms !== null && periods.indexOf(g.period_ms) < 0) periods.push(g.period_ms);
      var pts = [];
      g.step_cdf.x.forEach(function (x, k) { if (x !== null && x > 0) pts.push({x: x, y: g.step_cdf.p[k]}); });
      return {label: name(g), data: pts, borderColor: SC.palette[i % SC.palette.length], borderWidth: 1.5,
              pointRadius: 0, showLine: true};
    });
    // The axis reaches past the period so the real-time line is always in view.
    var xmax = 0;
    datasets.forEach(function (d) { d.data.forEach(function (p) { xmax = Math.max(xmax, p.x); }); });
    periods.forEach(function (p) { xmax = Math.max(xmax, 1.5 * p); });
    xmax = Math.pow(10, Math.ceil(Math.log10(xmax || 1)));
    return SC.chart('chart-cdf', {
      type: 'scatter', data: {datasets: datasets},
      options: {parsing: false,
                scales: {x: {type: 'logarithmic', max: xmax, title: {display: true, text: 'step time [ms] (log)'}},
                         y: {min: 0, max: 1, title: {display: true, text: 'fraction of steps'}}},
                plugins: {title: {display: true, text: 'step-time distribution (CDF)', align: 'start'},
                          legend: {position: 'bottom', labels: {boxWidth: 10}},
                          sc: {v: periods.map(function (p) { return {x: p, color: '#d62728', label: 'real-time: period ' + p + ' ms'}; })}}}});
  }

  function episodes() {
    var rows = D.episodes.map(function (e) {
      var outcome = e.error ? 'refused' : (e.contact ? 'CONTACT' : (e.success ? 'success' : 'failure'));
      return [e.link ? {text: 'replay', href: e.link} : {text: 'no folder', cls: 'muted'},
              {text: outcome, cls: e.success ? 'good' : 'bad'}, e.controller, e.backend,
              e.density > 0 ? SC.fmt(e.density, 1) : '-', e.pair, e.rep, SC.fmt(e.path_length, 2),
              SC.fmt(e.min_clearance, 3), SC.fmt(e.time, 1), e.error || e.termination];
    });
    document.getElementById('episodes').appendChild(SC.table(
        ['page', 'outcome', 'controller', 'backend', 'density', 'pair', 'rep', 'path [m]',
         'min clearance [m]', 'time [s]', 'termination'], rows));
  }

  function main() {
    resultsTable();
    markdown(D.table_md || '');
    var charts = [
      bars('chart-success', 'success rate', 'success rate', G.map(function (g) { return g.success_rate; }),
           G.map(function (g) { return g.success_ci; }), 1),
      bars('chart-length', 'path length (successful episodes)', 'm', G.map(function (g) { return g.path_length; }),
           G.map(function (g) { return g.path_length_ci; })),
      cdf()];
    episodes();
    var problems = [];
    charts.forEach(function (c, k) { if (!SC.canvasDrawn(c.canvas)) problems.push('chart ' + k + ' is blank'); });
    SC.finish({page: 'experiment', groups: G.length, episodes: D.episodes.length,
               links: D.episodes.filter(function (e) { return e.link; }).length, charts: charts.length,
               first_frame_ms: performance.now().toFixed(0)}, problems);
  }

  try { main(); } catch (e) { SC.fail(e); }
})();
