// vantage.run_episode: the planners' simulated episodes, for the Python module (python/vantage_module.cpp).
#pragma once

#include <pybind11/pybind11.h>

namespace vantage::python {

void add_episodes(pybind11::module_& m);

}  // namespace vantage::python
