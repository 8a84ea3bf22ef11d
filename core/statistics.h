// Summary statistics shared by the stages that report them.
#pragma once

#include <vector>

namespace proca {

// The median (upper median for an even count); 0 for no values.
double Median(std::vector<double> values);

}  // namespace proca
