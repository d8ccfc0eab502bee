// A trajectory as CSV: t, the nine states and the three inputs per sample, every number exact
// (%.17g). `felis simulate --csv` and the workbench's export write the same text.
#pragma once

#include <string>

#include "felis/integrate.hpp"

namespace felis {

std::string trajectory_csv(const Trajectory& trajectory);

}  // namespace felis
