// Dense SIFT on a regular grid, computed for the whole image at once (as
// VLFeat's dsift does) rather than keypoint by keypoint: per scale, the
// image is smoothed, its gradient split into 8 orientation channels with
// linear interpolation, each channel filtered with the bilinear cell
// kernel, and every descriptor read off as 4 x 4 cells x 8 channels. Then
// SIFT's normalisation (L2, clamp at 0.2, L2) and RootSIFT (L1, square
// root). Private to proca_retrieval.
#pragma once

#include <vector>

#include "retrieval/gray_image.h"

namespace proca {

// Rows of 128 floats: every `step` px, for each bin size (px per cell),
// descriptors whose 4 x 4 cells lie inside the image; those on flat ground
// (no gradient) are left out. The scales are computed on up to `threads`
// threads; the result does not depend on how many.
// `smoothing_magnif` as DenseVladOptions has it (0: sigma = bin / 3).
std::vector<float> DenseRootSiftGrid(const GrayImage& image, int step, const std::vector<float>& bin_sizes,
                                     int threads = 1, double smoothing_magnif = 0);

// The Gaussian sigma (px) smoothing a scale of cell size `bin`; 0: none.
double DenseSiftSmoothing(float bin, double smoothing_magnif);

}  // namespace proca
