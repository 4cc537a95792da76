// SPDX-License-Identifier: BSD-3-Clause
#include "bindings.hpp"
#include "layerscan/simd.hpp"
#include "layerscan/version.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "layerscan C++ core: multi-layer curvature description of RGB-D data";
  m.attr("__version__") = LAYERSCAN_VERSION;
  m.def("simd_level", &layerscan::simd_level_name,
        "The vector instructions the extractor's kernels use in this process: 'baseline', "
        "'avx2' or 'avx512' (the widest the processor has, at most LAYERSCAN_SIMD from the "
        "environment, read once).");
  layerscan::bindings::bind_config(m);
  layerscan::bindings::bind_description(m);
  layerscan::bindings::bind_extractor(m);
  layerscan::bindings::bind_sim(m);
  layerscan::bindings::bind_floor(m);  // before the grabber, whose floor property returns one
  layerscan::bindings::bind_frames(m);
  layerscan::bindings::bind_grabber(m);
  layerscan::bindings::bind_io(m);
  layerscan::bindings::bind_oni(m);
}
