// Matrix types of the learning code: one sample per row, float32, row-major
// (matches the PyTorch reference's layout, so shapes read the same).
#pragma once

#include <Eigen/Core>

namespace dspbench {

using MatRM = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using VecF = Eigen::VectorXf;
using VecD = Eigen::VectorXd;

}  // namespace dspbench
