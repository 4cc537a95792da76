// SPDX-License-Identifier: BSD-3-Clause
#include <pybind11/stl.h>

#include <algorithm>
#include <sstream>

#include "bindings.hpp"
#include "layerscan/config.hpp"
#include "layerscan/depth_image.hpp"
#include "layerscan/presets.hpp"

namespace layerscan::bindings {

namespace {

std::string field_doc(const char* unit, const char* doc, double default_value) {
  std::ostringstream s;
  s << doc << " [" << unit << "], default " << default_value;
  return s.str();
}

/// Keyword construction: start from the C++ defaults, set each keyword through its property
/// (so types are checked by the property), then validate the whole.
ExtractorConfig config_from_kwargs(const py::dict& kwargs) {
  py::object self = py::cast(ExtractorConfig{});
  for (const auto& item : kwargs) {
    const auto name = item.first.cast<std::string>();
    const auto& fields = config_fields();
    const bool known = name == "layer_heights" ||
                       std::any_of(fields.begin(), fields.end(),
                                   [&](const ConfigFieldInfo& f) { return f.name == name; });
    if (!known) throw py::type_error("ExtractorConfig has no field '" + name + "'");
    try {
      self.attr(name.c_str()) = item.second;
    } catch (py::error_already_set& e) {
      if (!e.matches(PyExc_TypeError)) throw;
      // pybind11's message lists every overload; name the field and what it takes instead.
      std::string type = "a list of numbers (m)";
      for (const auto& f : fields)
        if (f.name == name) type = f.type == "int" ? "an integer" : "a number";
      throw py::type_error(name + ": expected " + type + ", got " +
                           py::repr(item.second).cast<std::string>());
    }
  }
  ExtractorConfig c = self.cast<ExtractorConfig>();
  validate(c);
  return c;
}

}  // namespace

void bind_config(py::module_& m) {
  py::class_<ExtractorConfig> cfg(m, "ExtractorConfig",
                                  "Every parameter of the extractor (metres, radians, readings). "
                                  "Keyword construction; unset fields keep their defaults.");
  cfg.def(py::init([](const py::kwargs& kw) { return config_from_kwargs(kw); }))
      .def_readwrite("layer_heights", &ExtractorConfig::layer_heights,
                     (std::string(kLayerHeightsDoc) +
                      " [m]; layer i holds layer_heights[i] <= z < layer_heights[i+1]")
                         .c_str())
      .def_property_readonly("num_layers", &ExtractorConfig::num_layers)
      .def_property_readonly_static(
          "layer_heights_doc", [](const py::object&) { return std::string(kLayerHeightsDoc); },
          "what layer_heights means (its unit: m)")
      .def_property_readonly_static(
          "full_turn", [](const py::object&) { return ExtractorConfig::kFullTurn; },
          "the widest span a scan's readings may have (rad): 2 pi, with rounding slack")
      .def_property_readonly("num_readings", &ExtractorConfig::num_readings)
      .def(
          "validate", [](const ExtractorConfig& c) { validate(c); },
          "Raise ValueError naming the first invalid field.")
      .def_static(
          "fields",
          [] {
            py::list out;
            for (const auto& f : config_fields())
              out.append(py::dict(py::arg("name") = f.name, py::arg("type") = f.type,
                                  py::arg("unit") = f.unit, py::arg("doc") = f.doc,
                                  py::arg("default") = f.default_value, py::arg("min") = f.lo,
                                  py::arg("max") = f.hi));
            return out;
          },
          "The scalar fields: name, type, unit, doc, default, min and max (the closed bounds "
          "validate() checks, +-inf where there is none; layer_heights aside).")
      .def_static(
          "preset",
          [](const std::string& name, const py::kwargs& overrides) {
            py::dict fields = py::cast(preset(name)).attr("to_dict")();
            for (const auto& item : overrides) fields[item.first] = item.second;
            return config_from_kwargs(fields);
          },
          py::arg("name"),
          "The config of a sensor (see preset_names()), with fields overridden by keyword; "
          "ValueError for an unknown name, listing the names.")
      .def_static("preset_names", &preset_names, "The sensors preset() knows.")
      .def(py::pickle([](const ExtractorConfig& c) { return py::cast(c).attr("to_dict")(); },
                      [](const py::dict& d) { return config_from_kwargs(d); }));
#define LAYERSCAN_BIND_FIELD(type, name, value, lo, hi, unit, doc) \
  cfg.def_readwrite(#name, &ExtractorConfig::name, field_doc(unit, doc, value).c_str());
  LAYERSCAN_CONFIG_FIELDS(LAYERSCAN_BIND_FIELD)
#undef LAYERSCAN_BIND_FIELD
  cfg.def(
      "to_dict",
      [](const ExtractorConfig& c) {
        py::object self = py::cast(c);
        py::dict d;
        d["layer_heights"] = c.layer_heights;
        for (const auto& f : config_fields()) d[f.name.c_str()] = self.attr(f.name.c_str());
        return d;
      },
      "The configuration as a plain dict (JSON-ready).");
  cfg.def("__repr__", [](const ExtractorConfig& c) {
    return "ExtractorConfig(" + py::repr(py::cast(c).attr("to_dict")()).cast<std::string>() + ")";
  });

  py::class_<Intrinsics>(m, "Intrinsics", "Pinhole intrinsics of the depth camera [pixels].")
      .def(py::init([](double fx, double fy, double cx, double cy) {
             Intrinsics k{fx, fy, cx, cy};
             validate(k);
             return k;
           }),
           py::arg("fx") = Intrinsics{}.fx, py::arg("fy") = Intrinsics{}.fy,
           py::arg("cx") = Intrinsics{}.cx, py::arg("cy") = Intrinsics{}.cy)
      .def_readonly("fx", &Intrinsics::fx)
      .def_readonly("fy", &Intrinsics::fy)
      .def_readonly("cx", &Intrinsics::cx)
      .def_readonly("cy", &Intrinsics::cy)
      .def("__repr__", [](const Intrinsics& k) {
        std::ostringstream s;
        s << "Intrinsics(fx=" << k.fx << ", fy=" << k.fy << ", cx=" << k.cx << ", cy=" << k.cy
          << ")";
        return s.str();
      });
}

}  // namespace layerscan::bindings
