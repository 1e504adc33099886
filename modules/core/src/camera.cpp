#include "skytrack/core/camera.hpp"

#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace skytrack {

PinholeCamera::PinholeCamera(const CameraIntrinsics& intrinsics) : k_(intrinsics) {}

Result<PinholeCamera> PinholeCamera::create(const CameraIntrinsics& k) {
  if (k.width_px <= 0 || k.height_px <= 0)
    return make_error(ErrorCode::kInvalidArgument, "camera: image size must be positive, got " +
                                                       std::to_string(k.width_px) + "x" + std::to_string(k.height_px));
  if (!(k.fx_px > 0) || !(k.fy_px > 0) || !std::isfinite(k.fx_px) || !std::isfinite(k.fy_px))
    return make_error(ErrorCode::kInvalidArgument, "camera: focal lengths fx, fy must be positive and finite");
  if (!std::isfinite(k.cx_px) || !std::isfinite(k.cy_px))
    return make_error(ErrorCode::kInvalidArgument, "camera: principal point must be finite");
  for (double d : k.distortion)
    if (!std::isfinite(d)) return make_error(ErrorCode::kInvalidArgument, "camera: distortion coefficients must be finite");
  return PinholeCamera(k);
}

PinholeCamera PinholeCamera::from_hfov(int width_px, int height_px, double hfov_rad) {
  CameraIntrinsics k;
  k.width_px = width_px;
  k.height_px = height_px;
  k.fx_px = k.fy_px = 0.5 * width_px / std::tan(0.5 * hfov_rad);
  k.cx_px = 0.5 * (width_px - 1);
  k.cy_px = 0.5 * (height_px - 1);
  return PinholeCamera(k);
}

bool PinholeCamera::has_distortion() const {
  for (double d : k_.distortion)
    if (d != 0.0) return true;
  return false;
}

Vec2 PinholeCamera::distort(const Vec2& xy) const {
  const auto& d = k_.distortion;
  const double x = xy.x(), y = xy.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
  return {x * radial + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x),
          y * radial + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y};
}

Vec2 PinholeCamera::undistort(const Vec2& xy_d) const {
  if (!has_distortion()) return xy_d;
  // Gauss-Newton on distort(xy) = xy_d with a numeric Jacobian; converges in a few steps for
  // realistic lenses (the fixed-point iteration OpenCV uses diverges for strong barrel distortion).
  Vec2 xy = xy_d;
  for (int it = 0; it < 20; ++it) {
    const Vec2 r = distort(xy) - xy_d;
    if (r.squaredNorm() < 1e-24) break;
    constexpr double h = 1e-7;
    Eigen::Matrix2d J;
    J.col(0) = (distort(xy + Vec2(h, 0)) - distort(xy - Vec2(h, 0))) / (2 * h);
    J.col(1) = (distort(xy + Vec2(0, h)) - distort(xy - Vec2(0, h))) / (2 * h);
    xy -= J.lu().solve(r);
  }
  return xy;
}

std::optional<Vec2> PinholeCamera::project(const Vec3& p_cam) const { return project(p_cam, nullptr); }

std::optional<Vec2> PinholeCamera::project(const Vec3& p, Eigen::Matrix<double, 2, 3>* J) const {
  if (!(p.z() > 1e-12)) return std::nullopt;
  const double iz = 1.0 / p.z();
  const Vec2 xy(p.x() * iz, p.y() * iz);
  const Vec2 xyd = distort(xy);
  if (J) {
    // d(uv)/d(xyd) * d(xyd)/d(xy) * d(xy)/d(p)
    const auto& d = k_.distortion;
    const double x = xy.x(), y = xy.y(), r2 = x * x + y * y;
    const double radial = 1 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
    const double dradial_dr2 = d[0] + r2 * (2 * d[1] + 3 * r2 * d[4]);
    Eigen::Matrix2d Jd;
    Jd(0, 0) = radial + x * dradial_dr2 * 2 * x + 2 * d[2] * y + d[3] * 6 * x;
    Jd(0, 1) = x * dradial_dr2 * 2 * y + 2 * d[2] * x + d[3] * 2 * y;
    Jd(1, 0) = y * dradial_dr2 * 2 * x + d[2] * 2 * x + 2 * d[3] * y;
    Jd(1, 1) = radial + y * dradial_dr2 * 2 * y + d[2] * 6 * y + 2 * d[3] * x;
    Eigen::Matrix<double, 2, 3> Jp;
    Jp << iz, 0, -x * iz, 0, iz, -y * iz;
    Eigen::Matrix2d K = Eigen::Matrix2d::Zero();
    K(0, 0) = k_.fx_px;
    K(1, 1) = k_.fy_px;
    *J = K * Jd * Jp;
  }
  return Vec2(k_.fx_px * xyd.x() + k_.cx_px, k_.fy_px * xyd.y() + k_.cy_px);
}

Vec3 PinholeCamera::unproject(const Vec2& uv) const {
  const Vec2 xyd((uv.x() - k_.cx_px) / k_.fx_px, (uv.y() - k_.cy_px) / k_.fy_px);
  const Vec2 xy = undistort(xyd);
  return Vec3(xy.x(), xy.y(), 1.0).normalized();
}

namespace {

Result<PinholeCamera> from_matrices(const std::string& path, int w, int h, const std::vector<double>& K,
                                    const std::vector<double>& D) {
  if (K.size() != 9) return make_error(ErrorCode::kParseError, path + ": camera_matrix must have 9 values, has " + std::to_string(K.size()));
  if (!(D.size() == 0 || D.size() == 4 || D.size() == 5))
    return make_error(ErrorCode::kUnsupported, path + ": distortion_coefficients has " + std::to_string(D.size()) +
                                                   " values; only the 4- or 5-coefficient plumb_bob model is supported");
  CameraIntrinsics k;
  k.width_px = w;
  k.height_px = h;
  k.fx_px = K[0];
  k.fy_px = K[4];
  k.cx_px = K[2];
  k.cy_px = K[5];
  for (std::size_t i = 0; i < D.size(); ++i) k.distortion[i] = D[i];
  auto cam = PinholeCamera::create(k);
  if (!cam) return make_error(cam.error().code, path + ": " + cam.error().message);
  return cam;
}

// An OpenCV matrix node is checked before cv::read sees it: OpenCV 4.6 sizes the matrix from rows and
// cols without checking them, so a missing or wild "cols" asks for gigabytes (found by fuzzing).
Status check_opencv_matrix(const cv::FileNode& n, const std::string& path, const char* key) {
  if (n.empty() || n.isNone()) return {};  // absent: the callers say what is missing
  if (!n.isMap()) return make_error(ErrorCode::kParseError, path + ": '" + key + "' is not an !!opencv-matrix");
  const cv::FileNode rows = n["rows"];
  const cv::FileNode cols = n["cols"];
  const cv::FileNode data = n["data"];
  if (!rows.isInt() || !cols.isInt() || !n["dt"].isString() || !data.isSeq())
    return make_error(ErrorCode::kParseError, path + ": '" + key + "' needs integer rows and cols, a dt and a data list");
  const int r = static_cast<int>(rows);
  const int c = static_cast<int>(cols);
  if (r < 1 || c < 1 || r > 16 || c > 16 || static_cast<std::size_t>(r * c) != data.size())
    return make_error(ErrorCode::kParseError, path + ": '" + key + "' is " + std::to_string(r) + " x " + std::to_string(c) +
                                                  " with " + std::to_string(data.size()) + " values");
  return {};
}

Result<PinholeCamera> load_opencv(const std::string& path) {
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ)) return make_error(ErrorCode::kParseError, path + ": OpenCV cannot open it as a calibration file");
  } catch (const std::exception& e) {  // cv::Exception, and std::length_error from OpenCV 4.6's parser (fuzzing)
    return make_error(ErrorCode::kParseError, path + ": " + e.what());
  }
  cv::Mat K, D;
  int w = 0, h = 0;
  // Reading a malformed node (a matrix without its dt, a string where a number goes) throws
  // cv::Exception: found by fuzz/camera_calibration_fuzz.cpp.
  try {
    for (const char* key : {"camera_matrix", "distortion_coefficients"})
      if (auto st = check_opencv_matrix(fs[key], path, key); !st) return st.error();
    fs["camera_matrix"] >> K;
    fs["distortion_coefficients"] >> D;
    fs["image_width"] >> w;
    fs["image_height"] >> h;
  } catch (const std::exception& e) {
    return make_error(ErrorCode::kParseError, path + ": malformed calibration value: " + e.what());
  }
  if (K.empty()) return make_error(ErrorCode::kParseError, path + ": missing key 'camera_matrix'");
  if (w <= 0 || h <= 0) return make_error(ErrorCode::kParseError, path + ": missing or invalid 'image_width'/'image_height'");
  if (K.channels() != 1 || (!D.empty() && D.channels() != 1))
    return make_error(ErrorCode::kParseError, path + ": 'camera_matrix' and 'distortion_coefficients' must have one channel");
  K.convertTo(K, CV_64F);
  std::vector<double> kv(K.begin<double>(), K.end<double>());
  std::vector<double> dv;
  if (!D.empty()) {
    D.convertTo(D, CV_64F);
    dv.assign(D.begin<double>(), D.end<double>());
  }
  return from_matrices(path, w, h, kv, dv);
}

// ROS camera_info YAML, and OpenCV's YAML calibration files once their "%YAML:1.0" line is removed:
// both hold image_width, image_height and camera_matrix / distortion_coefficients maps with a data list
// (OpenCV's carry an !!opencv-matrix tag and a dt, which are not needed). OpenCV's own YAML reader is not
// used for them: OpenCV 4.6's cv::FileStorage loops forever on some malformed files (found by
// fuzz/camera_calibration_fuzz.cpp; a 60-byte input), which a calibration loader must not do.
Result<PinholeCamera> load_yaml_calibration(const std::string& text, const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return make_error(ErrorCode::kParseError, path + ": " + e.what());
  }
  auto need = [&](const char* key) -> Result<YAML::Node> {
    if (!root[key]) return make_error(ErrorCode::kParseError, path + ": missing key '" + key + "'");
    return root[key];
  };
  try {
    auto w = need("image_width");
    if (!w) return w.error();
    auto h = need("image_height");
    if (!h) return h.error();
    auto km = need("camera_matrix");
    if (!km) return km.error();
    if (!(*km)["data"]) return make_error(ErrorCode::kParseError, path + ": missing key 'camera_matrix.data'");
    std::vector<double> K = (*km)["data"].as<std::vector<double>>();
    std::vector<double> D;
    if (root["distortion_model"]) {
      const auto model = root["distortion_model"].as<std::string>();
      if (model != "plumb_bob" && model != "radtan")
        return make_error(ErrorCode::kUnsupported, path + ": distortion_model '" + model + "' is not supported (plumb_bob only)");
    }
    if (root["distortion_coefficients"] && root["distortion_coefficients"]["data"])
      D = root["distortion_coefficients"]["data"].as<std::vector<double>>();
    return from_matrices(path, w->as<int>(), h->as<int>(), K, D);
  } catch (const YAML::Exception& e) {
    return make_error(ErrorCode::kParseError, path + ": malformed value: " + e.what());
  }
}

}  // namespace

Result<PinholeCamera> load_camera(const std::string& path) {
  if (!std::filesystem::exists(path)) return make_error(ErrorCode::kNotFound, path + ": no such calibration file");
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  // OpenCV's XML (a file that begins as XML) goes to cv::FileStorage; its YAML and ROS's to yaml-cpp.
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && (text.compare(first, 5, "<?xml") == 0 || text.compare(first, 16, "<opencv_storage>") == 0))
    return load_opencv(path);
  if (text.rfind("%YAML", 0) == 0) {
    const auto eol = text.find('\n');
    text = eol == std::string::npos ? std::string() : text.substr(eol + 1);  // the YAML 1.0 directive yaml-cpp refuses
  }
  return load_yaml_calibration(text, path);
}

}  // namespace skytrack
