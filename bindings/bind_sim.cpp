// SPDX-License-Identifier: BSD-3-Clause
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "layerscan/sim/camera.hpp"
#include "layerscan/structured_light.hpp"

namespace layerscan::bindings {

void bind_sim(py::module_& m) {
  using namespace layerscan::sim;
  auto s = m.def_submodule("sim", "Ray-casting RGB-D scene simulator (C++ core).");

  py::class_<Wall>(s, "Wall", "A vertical planar segment [m].")
      .def(py::init([](const Eigen::Vector2d& a, const Eigen::Vector2d& b, double h) {
             return Wall{a, b, h};
           }),
           py::arg("start"), py::arg("end"), py::arg("height") = Wall{}.height)
      .def_readwrite("start", &Wall::start)
      .def_readwrite("end", &Wall::end)
      .def_readwrite("height", &Wall::height);
  py::class_<Box>(s, "Box",
                  "A box on the floor: centre, footprint size (length, width), yaw [m, rad].")
      .def(
          py::init([](const Eigen::Vector2d& c, const Eigen::Vector2d& size, double yaw, double h) {
            return Box{c, size, yaw, h};
          }),
          py::arg("center"), py::arg("size"), py::arg("yaw") = 0.0,
          py::arg("height") = Box{}.height)
      .def_readwrite("center", &Box::center)
      .def_readwrite("size", &Box::size)
      .def_readwrite("yaw", &Box::yaw)
      .def_readwrite("height", &Box::height)
      .def("corners", &Box::corners, "Footprint corners, counter-clockwise.");
  py::class_<Cylinder>(s, "Cylinder", "A vertical cylinder on the floor [m].")
      .def(py::init([](const Eigen::Vector2d& c, double r, double h) {
             return Cylinder{c, r, h};
           }),
           py::arg("center"), py::arg("radius"), py::arg("height") = Cylinder{}.height)
      .def_readwrite("center", &Cylinder::center)
      .def_readwrite("radius", &Cylinder::radius)
      .def_readwrite("height", &Cylinder::height);
  py::class_<Scene>(s, "Scene", "Walls, boxes and cylinders; a floor and optional ceiling.")
      .def(py::init<>())
      .def_readwrite("walls", &Scene::walls)
      .def_readwrite("boxes", &Scene::boxes)
      .def_readwrite("cylinders", &Scene::cylinders)
      .def_readwrite("floor", &Scene::floor)
      .def_readwrite("ceiling", &Scene::ceiling);

  py::class_<Camera>(s, "Camera", "A Kinect-like depth camera.")
      .def(py::init<>())
      .def_static("kinect", &Camera::kinect, py::arg("height"), py::arg("pitch") = 0.0,
                  py::arg("roll") = 0.0,
                  "VGA, f = 525, at height [m] looking along +x, pitched down and rolled [rad].")
      .def_readwrite("width", &Camera::width)
      .def_readwrite("height", &Camera::height)
      .def_readwrite("intrinsics", &Camera::intrinsics)
      .def_readwrite("T_base_camera", &Camera::T_base_camera)
      .def_readwrite("depth_min", &Camera::depth_min)
      .def_readwrite("depth_max", &Camera::depth_max);

  py::enum_<NoiseModel>(s, "NoiseModel")
      .value("none", NoiseModel::None)
      .value("gaussian", NoiseModel::Gaussian)
      .value("kinect", NoiseModel::Kinect);
  py::class_<Noise>(s, "Noise", "Depth noise: model, sigma [m], seed.")
      .def(py::init([](NoiseModel model, double sigma, std::uint64_t seed) {
             return Noise{model, sigma, seed};
           }),
           py::arg("model") = NoiseModel::None, py::arg("sigma") = 0.0, py::arg("seed") = 0)
      .def_readwrite("model", &Noise::model)
      .def_readwrite("sigma", &Noise::sigma)
      .def_readwrite("seed", &Noise::seed);

  py::enum_<HitKind>(s, "HitKind", "What a pixel hit (the kind part of a label).")
      .value("none", HitKind::None)
      .value("wall", HitKind::Wall)
      .value("box", HitKind::Box)
      .value("cylinder", HitKind::Cylinder)
      .value("floor", HitKind::Floor)
      .value("ceiling", HitKind::Ceiling);
  s.def(
      "decode_labels",
      [](const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>& labels) {
        const auto n = labels.size();
        py::array_t<std::int64_t> kind(n), index(n), face(n);
        const auto* l = labels.data();
        for (py::ssize_t i = 0; i < n; ++i) {
          const auto label = static_cast<std::int32_t>(l[i]);
          kind.mutable_data()[i] = static_cast<std::int64_t>(label_kind(label));
          index.mutable_data()[i] = label_index(label);
          face.mutable_data()[i] = label_face(label);
        }
        return py::make_tuple(kind, index, face);
      },
      py::arg("labels"), "(kind, index, face) int64 arrays (flat) of render()'s labels.");
  s.def(
      "structured_light_sigma", [](double z) { return structured_light_sigma(z); }, py::arg("z"),
      "Depth noise (m) of a structured-light camera at depth z (m), Nguyen et al. 2012: "
      "0.0012 + 0.0019 (z - 0.4)^2, constant below 0.4 m.");
  s.def(
      "render",
      [](const Scene& scene, const Camera& camera, const Noise& noise) {
        Rendering r;
        {
          py::gil_scoped_release release;
          r = render(scene, camera, noise);
        }
        py::array_t<float> depth({r.height, r.width});
        py::array_t<std::int32_t> labels({r.height, r.width});
        std::copy(r.depth.begin(), r.depth.end(), depth.mutable_data());
        std::copy(r.labels.begin(), r.labels.end(), labels.mutable_data());
        return py::make_tuple(depth, labels);
      },
      py::arg("scene"), py::arg("camera"), py::arg("noise") = Noise{},
      "Ray-cast a depth image: (depth float32 (H, W) metres, 0 = none; labels int32 (H, W) "
      "kind << 24 | index << 8 | face of each pixel's noise-free hit).");
}

}  // namespace layerscan::bindings
