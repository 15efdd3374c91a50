// Runs before everything else: collects errors and warnings for the page's status element
// (the browser test reads it), so nothing that goes wrong passes silently.
window.SC = {errors: [], warnings: []};
window.addEventListener('error', function (e) {
  SC.errors.push(String(e.message || e) + (e.filename ? ' (' + e.filename + ':' + e.lineno + ')' : ''));
});
window.addEventListener('unhandledrejection', function (e) {
  SC.errors.push('unhandled rejection: ' + e.reason);
});
(function () {
  var error = console.error.bind(console), warn = console.warn.bind(console);
  console.error = function () {
    SC.errors.push(Array.prototype.map.call(arguments, String).join(' '));
    error.apply(null, arguments);
  };
  console.warn = function () {
    SC.warnings.push(Array.prototype.map.call(arguments, String).join(' '));
    warn.apply(null, arguments);
  };
})();
