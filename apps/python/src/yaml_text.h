// Python values as YAML text, for scenario key-path overrides (ScenarioOverride::value).
#pragma once

#include <string>

#include <pybind11/pybind11.h>

#include "spatialchain/sim/scenario.h"

namespace spatialchain::python {

namespace py = pybind11;

// bool → true / false, int, float (shortest round trip; ±.inf, .nan), None → null, lists and
// tuples → [a, b], dicts → {k: v}, numpy scalars and arrays by their Python values. A str at the
// top is YAML text as on the command line ("faces", "{kind: lidar}"); strings inside lists and
// dicts are quoted. Throws std::invalid_argument naming `field` for anything else.
std::string ToYamlText(const py::handle& value, const std::string& field);

// {"controller.collision_form": "faces", "world.forest.density": 0.4} → overrides in order.
ScenarioOverrides OverridesArg(const py::handle& overrides);

}  // namespace spatialchain::python
