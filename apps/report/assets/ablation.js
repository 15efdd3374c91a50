// The ablation page (table.json of `spatialchain merge`): per group a table of the cells against
// the baseline cell and a bar chart of the success rates with their Wilson intervals.
(function () {
  'use strict';
  var D = SC.data, DASH = '\u2013';

  function ok(v) { return typeof v === 'number' && isFinite(v); }
  function num(v, digits) { return ok(v) ? v.toFixed(digits) : DASH; }
  function signed(v, digits) { return ok(v) ? (v >= 0 ? '+' : '') + v.toFixed(digits) : DASH; }
  function interval(ci, digits) {
    return ci && ok(ci[0]) && ok(ci[1]) ? ' [' + num(ci[0], digits) + ', ' + num(ci[1], digits) + ']' : '';
  }
  // Mean ± half-width of its interval (n = 1: no interval).
  function meanCi(m, digits) {
    if (!m || !ok(m.mean)) return DASH;
    if (!ok(m.n) || m.n < 2 || !ok(m.ci[0]) || !ok(m.ci[1])) return num(m.mean, digits) + ' (n=' + (ok(m.n) ? m.n : DASH) + ')';
    return num(m.mean, digits) + ' \u00b1 ' + num((m.ci[1] - m.ci[0]) / 2, digits) + ' (n=' + m.n + ')';
  }
  function diff(m, digits) {
    if (!m || !ok(m.mean)) return DASH;
    return signed(m.mean, digits) + interval(m.ci, digits) + ' (n=' + (ok(m.n) ? m.n : DASH) + ')';
  }
  function count(v) { return ok(v) ? String(v) : DASH; }

  function row(c) {
    var v = c.vs_baseline, timing = D.timing;
    // No pairs (every episode refused on one side): no test to show.
    var test = c.baseline || !v ? {text: 'baseline', cls: 'muted'} :
        (v.pairs === 0 ? DASH : {text: count(v.b) + ' / ' + count(v.c) + ', p = ' + num(v.mcnemar_p, 4),
                                 cls: ok(v.mcnemar_p) && v.mcnemar_p < 0.05 ? 'bad' : ''});
    return [c.cell, count(c.episodes) + '/' + count(c.expected),
            {text: ok(c.success_rate) ? num(c.success_rate, 2) + interval(c.success_ci, 2) : DASH,
             cls: ok(c.success_rate) && c.success_rate < 1 ? 'bad' : ''},
            {text: count(c.contacts), cls: c.contacts > 0 ? 'bad' : ''},
            {text: count(c.errors), cls: c.errors > 0 ? 'bad' : ''},
            test, meanCi(c.path_length_m, 2), v ? diff(v.path_length_diff_m, 2) : '',
            timing ? num(c.step_p50_ms, 2) + ' / ' + num(c.step_p99_ms, 2) : DASH,
            v ? (timing ? diff(v.step_p50_diff_ms, 3) : DASH) : '',
            num(c.solve_failures_mean, 1), num(c.stuck_time_mean_s, 2)];
  }

  // The names must come out as text (user grids): the first column holds exactly them.
  function checkNames(t, g, problems) {
    var rows = t.querySelectorAll('tr');
    g.cells.forEach(function (c, i) {
      var td = rows[i + 1] && rows[i + 1].firstChild;
      if (!td || !td.firstChild || td.firstChild.nodeValue !== c.cell) problems.push('cell ' + i + ' of ' + g.group + ' not shown as text');
    });
  }

  function table(g) {
    var t = SC.table(['cell', 'episodes', 'success [95 %]', 'contacts', 'errors',
                      'McNemar b / c, p', 'path length [m]', '\u0394 path [m] [95 %]',
                      'step p50 / p99 [ms]', '\u0394 step p50 [ms] [95 %]', 'unsolved ticks / ep.',
                      'stuck time / ep. [s]'], g.cells.map(row));
    var rows = t.querySelectorAll('tr');
    g.cells.forEach(function (c, i) {
      if (!c.baseline) return;
      rows[i + 1].classList.add('baseline');
      rows[i + 1].firstChild.appendChild(SC.el('span', {class: 'tag'}, 'baseline'));
    });
    return t;
  }

  function chart(canvas, g) {
    var colors = g.cells.map(function (c) { return c.baseline ? '#5d6778' : SC.palette[0]; });
    return SC.chart(canvas, {
      type: 'bar',
      data: {labels: g.cells.map(function (c) { return c.cell; }),
             datasets: [{label: 'success rate', backgroundColor: colors,
                         data: g.cells.map(function (c) { return ok(c.success_rate) ? c.success_rate : null; })}]},
      options: {scales: {y: {min: 0, max: 1, title: {display: true, text: 'success rate'}}},
                plugins: {legend: {display: false},
                          title: {display: true, align: 'start',
                                  text: g.group + ': success rate per cell (95 % Wilson; grey: baseline)'},
                          sc: {errorBars: g.cells.map(function (c) { return ok(c.success_rate) ? c.success_ci : null; })}}}});
  }

  function header() {
    var s = document.getElementById('runs');
    var text = count(D.present) + ' of ' + count(D.runs) + ' runs present';
    if (ok(D.duplicates) && D.duplicates > 0) {
      text += '; ' + D.duplicates + ' duplicates (' + count(D.conflicting_duplicates) + ' differing)';
    }
    if (!D.timing) text += '; timing left out of this run (--no-timing)';
    s.textContent = text + '.';
    if (ok(D.present) && ok(D.runs) && D.present < D.runs) {
      s.appendChild(SC.el('span', {class: 'warn'}, ' INCOMPLETE: rows count only what ran.'));
    }
  }

  function main() {
    header();
    var box = document.getElementById('groups'), charts = [], cells = 0, problems = [];
    D.groups.forEach(function (g, i) {
      var sec = SC.el('section', {class: 'group'}), wrap = SC.el('div', {class: 'wrap'});
      var plot = SC.el('div', {class: 'plot'}), canvas = SC.el('canvas', {id: 'chart-' + i});
      var t = table(g);
      checkNames(t, g, problems);
      sec.appendChild(SC.el('h2', {}, g.group));
      wrap.appendChild(t);
      sec.appendChild(wrap);
      plot.appendChild(canvas);
      sec.appendChild(plot);
      box.appendChild(sec);
      charts.push(chart(canvas, g));
      cells += g.cells.length;
    });
    charts.forEach(function (c, k) { if (!SC.canvasDrawn(c.canvas)) problems.push('chart ' + k + ' is blank'); });
    SC.finish({page: 'ablation', groups: D.groups.length, cells: cells, charts: charts.length,
               first_frame_ms: performance.now().toFixed(0)}, problems);
  }

  try { main(); } catch (e) { SC.fail(e); }
})();
