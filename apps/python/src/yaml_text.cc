#include "yaml_text.h"

#include <cmath>
#include <stdexcept>

namespace spatialchain::python {
namespace {

// A YAML double-quoted scalar (JSON escapes are valid YAML).
std::string Quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        out += c;
    }
  }
  return out + "\"";
}

std::string Yaml(const py::handle& v, const std::string& field, bool top) {
  if (v.is_none()) return "null";
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v)) return std::string(py::str(v));
  if (py::isinstance<py::float_>(v)) {
    const double d = v.cast<double>();
    if (std::isnan(d)) return ".nan";
    if (std::isinf(d)) return d > 0 ? ".inf" : "-.inf";
    return std::string(py::repr(v));
  }
  if (py::isinstance<py::str>(v))
    return top ? v.cast<std::string>() : Quoted(v.cast<std::string>());
  if (py::isinstance<py::dict>(v)) {
    std::string out = "{";
    bool first = true;
    for (const auto& item : py::reinterpret_borrow<py::dict>(v)) {
      const std::string key = py::str(item.first);
      out += (first ? "" : ", ") + Quoted(key) + ": " + Yaml(item.second, field + "." + key, false);
      first = false;
    }
    return out + "}";
  }
  // numpy scalars and arrays: their Python values.
  if (py::hasattr(v, "tolist") && !py::isinstance<py::list>(v)) {
    return Yaml(v.attr("tolist")(), field, top);
  }
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    std::string out = "[";
    int i = 0;
    for (const auto& e : v) {
      out += (i ? ", " : "") + Yaml(e, field + "[" + std::to_string(i) + "]", false);
      ++i;
    }
    return out + "]";
  }
  throw std::invalid_argument(field + ": cannot write a " +
                              std::string(py::str(py::type::of(v).attr("__name__"))) +
                              " as YAML (expected bool, number, str, None, list, tuple or dict)");
}

}  // namespace

std::string ToYamlText(const py::handle& value, const std::string& field) {
  return Yaml(value, field, true);
}

ScenarioOverrides OverridesArg(const py::handle& overrides) {
  ScenarioOverrides out;
  if (overrides.is_none()) return out;
  if (!py::isinstance<py::dict>(overrides)) {
    throw std::invalid_argument("overrides: expected a dict {\"section.key\": value}");
  }
  for (const auto& item : py::reinterpret_borrow<py::dict>(overrides)) {
    if (!py::isinstance<py::str>(item.first)) {
      throw std::invalid_argument("overrides: keys must be strings (dotted paths)");
    }
    const std::string key = item.first.cast<std::string>();
    if (key.empty()) throw std::invalid_argument("overrides: empty key");
    out.push_back({key, ToYamlText(item.second, "overrides['" + key + "']")});
  }
  return out;
}

}  // namespace spatialchain::python
