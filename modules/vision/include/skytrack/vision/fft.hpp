#pragma once
// Small FFT helpers for correlation filters, on top of OpenCV's cv::dft (a well-kept, fast FFT).
// Spectra are full-size complex matrices (CV_32FC2, no CCS packing): element-wise products, sums
// over channels and divisions stay plain loops, and the layout is the textbook one:
//   X[k, l] = sum_{y, x} x[y, x] exp(-2 pi i (k y / rows + l x / cols)).
// All outputs are (re)allocated only when their size or type changes, so per-frame calls reuse memory.

#include <opencv2/core.hpp>

namespace skytrack::vision::fft {

// Spectrum of a real CV_32F matrix (2-D, or 1-D along each row with rows_only).
void forward(const cv::Mat& real, cv::Mat& spectrum, bool rows_only = false);
// Real part of the inverse transform, scaled by 1/N (N = elements, or row length with rows_only).
void inverse_real(const cv::Mat& spectrum, cv::Mat& real, bool rows_only = false);
// Complex inverse transform, scaled by 1/N.
void inverse(const cv::Mat& spectrum, cv::Mat& complex_out, bool rows_only = false);

// out = a .* b
void mul(const cv::Mat& a, const cv::Mat& b, cv::Mat& out);
// acc += a .* conj(b); acc must already have a's size and type (e.g. zeroed).
void mul_conj_accumulate(const cv::Mat& a, const cv::Mat& b, cv::Mat& acc);
// out = a ./ (b + lambda), lambda added to b's real part.
void divide(const cv::Mat& a, const cv::Mat& b, double lambda, cv::Mat& out);
// out = (1 - rate) * out + rate * x, element-wise on any float matrix (model interpolation).
void blend(const cv::Mat& x, double rate, cv::Mat& out);
// sum |X|^2 over a spectrum; by Parseval this is N * sum x^2 of the signal.
double energy(const cv::Mat& spectrum);
// Spectra of planes stacked vertically (plane_rows rows each), translated: out is the spectrum of
// g[y, x] = f[y + dy, x + dx] (cyclic; sub-sample shifts interpolate by the shift theorem,
// G[k, l] = F[k, l] exp(2 pi i (k' dy / rows + l' dx / cols)), k' and l' the signed frequencies).
void translate(const cv::Mat& spectra, int plane_rows, double dx, double dy, cv::Mat& out);

// Size at least n for which cv::dft is fast (products of 2, 3 and 5).
int optimal_size(int n);

}  // namespace skytrack::vision::fft
