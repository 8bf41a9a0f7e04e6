// SPDX-License-Identifier: Apache-2.0
#pragma once
// The kernelised correlation filter in the Fourier domain (method.md 1.1,
// paper eq. 8-21): spectra of windowed feature channels, kernel correlation,
// training and detection. Spectra are full complex CV_32FC2 matrices.
#include <vector>

#include <opencv2/core.hpp>

#include "track/params.hpp"

namespace followd::track {

struct Kernel {
  KernelType type = KernelType::gaussian;
  double sigma = 0.5;   ///< Gaussian width
  double poly_a = 1.0;  ///< polynomial (x.z/N + a)^b
  double poly_b = 2.0;
};

/// Windowed channels -> spectra: out[c] = DFT(window .* channels[c]).
void windowed_spectra(const std::vector<cv::Mat>& channels, const cv::Mat& window, std::vector<cv::Mat>& out,
                      cv::Mat& scratch);

/// Sum over channels of |X|^2 / N: by Parseval the squared norm of the signal.
[[nodiscard]] double spectral_energy(const std::vector<cv::Mat>& spectra);

struct CorrelationScratch {
  cv::Mat product;
  cv::Mat sum;
  cv::Mat spatial;
};

/// Kernel correlation of z against x, returned as its spectrum `kf`
/// (k^{xz} of method.md 1.1). xx and zz are spectral_energy() of x and z.
void kernel_correlation(const Kernel& kernel, const std::vector<cv::Mat>& xf, double xx,
                        const std::vector<cv::Mat>& zf, double zz, cv::Mat& kf, CorrelationScratch& s);

/// alpha^ = y^ / (k^ + lambda), element-wise complex.
void train_alpha(const cv::Mat& yf, const cv::Mat& kf, double lambda, cv::Mat& alphaf);

/// response = real(IDFT(alpha^ .* k^)).
void response_map(const cv::Mat& alphaf, const cv::Mat& kzf, cv::Mat& response, cv::Mat& scratch);

/// Gaussian regression target peaked at zero shift (wrapping), as its spectrum.
[[nodiscard]] cv::Mat gaussian_label_spectrum(cv::Size grid, double sigma_cells);

struct Peak {
  double value = 0.0;
  double psr = 0.0;
  double dx_cells = 0.0;  ///< sub-cell displacement, wrapped to (-cols/2, cols/2]
  double dy_cells = 0.0;
};

/// Peak, sub-cell location (parabola through neighbours) and the
/// peak-to-sidelobe ratio with a (2r+1)^2 exclusion window.
[[nodiscard]] Peak find_peak(const cv::Mat& response, int exclusion_cells);

}  // namespace followd::track
