#include "p4pcal/calibrate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <numeric>
#include <set>
#include <sstream>
#include <thread>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>

#include "p4pcal/estimator.h"
#include "p4pcal/io.h"
#include "p4pcal/names.h"
#include "projection.h"

namespace p4pcal {
namespace {

constexpr int kIntr = kNumIntrinsicParameters;
constexpr int kPose = internal::kNumPoseParameters;
constexpr int kWarp = 2;

// A view's points as the solve uses them: target (X, Y), the warp basis of mrcal's board model
// (1 - x_r^2, 1 - y_r^2 with x_r, y_r the point's position scaled to [-1, 1] across the board),
// the observation and 1 / s_i.
struct ViewPoints {
  std::vector<int> index;  // target point index of each entry
  std::vector<Eigen::Vector2d> xy_mm, warp_basis, pixels_px;
  std::vector<double> inverse_sigma;
  int size() const { return static_cast<int>(index.size()); }
};

// Whitened residuals of one view: (projection - observation) / s_i, through the full camera
// model with the board point lifted off the plane by the warp. With a fixed aspect ratio fy is
// fx * aspect (the fy slot of the block is then ignored and held constant).
class ViewCost : public ceres::CostFunction {
 public:
  ViewCost(const ViewPoints* points, bool fix_aspect, double aspect)
      : points_(points), fix_aspect_(fix_aspect), aspect_(aspect) {
    set_num_residuals(2 * points->size());
    *mutable_parameter_block_sizes() = {kIntr, kPose, kWarp};
  }

  template <typename T>
  bool Residuals(const T* intrinsics, const T* pose, const T* warp, T* residuals) const {
    T k[kIntr];
    std::copy(intrinsics, intrinsics + kIntr, k);
    if (fix_aspect_) k[1] = k[0] * aspect_;
    T r[9];
    internal::RotationOfPose(pose, r);
    for (int p = 0; p < points_->size(); ++p) {
      const Eigen::Vector2d& xy = points_->xy_mm[p];
      const Eigen::Vector2d& basis = points_->warp_basis[p];
      const T z = warp[0] * basis(0) + warp[1] * basis(1);
      T camera[3];
      for (int i = 0; i < 3; ++i) camera[i] = r[3 * i] * xy(0) + r[3 * i + 1] * xy(1) + r[3 * i + 2] * z + pose[3 + i];
      if (!(camera[2] > T(0.0))) return false;
      const Eigen::Matrix<T, 2, 1> n(camera[0] / camera[2], camera[1] / camera[2]);
      const Eigen::Matrix<T, 2, 1> pixel = PixelFromNormalized<T, T>(k, n);
      residuals[2 * p] = (pixel(0) - points_->pixels_px[p](0)) * points_->inverse_sigma[p];
      residuals[2 * p + 1] = (pixel(1) - points_->pixels_px[p](1)) * points_->inverse_sigma[p];
    }
    return true;
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    if (jacobians == nullptr) return Residuals(parameters[0], parameters[1], parameters[2], residuals);
    using Jet = ceres::Jet<double, kIntr + kPose + kWarp>;
    Jet x[kIntr + kPose + kWarp];
    for (int i = 0; i < kIntr; ++i) x[i] = Jet(parameters[0][i], i);
    for (int i = 0; i < kPose; ++i) x[kIntr + i] = Jet(parameters[1][i], kIntr + i);
    for (int i = 0; i < kWarp; ++i) x[kIntr + kPose + i] = Jet(parameters[2][i], kIntr + kPose + i);
    std::vector<Jet> r(num_residuals());
    if (!Residuals(x, x + kIntr, x + kIntr + kPose, r.data())) return false;
    const int sizes[3] = {kIntr, kPose, kWarp}, offsets[3] = {0, kIntr, kIntr + kPose};
    for (int row = 0; row < num_residuals(); ++row) {
      residuals[row] = r[row].a;
      for (int b = 0; b < 3; ++b) {
        if (jacobians[b] == nullptr) continue;
        for (int c = 0; c < sizes[b]; ++c) jacobians[b][row * sizes[b] + c] = r[row].v(offsets[b] + c);
      }
    }
    return true;
  }

 private:
  const ViewPoints* points_;
  bool fix_aspect_;
  double aspect_;
};

// The state of the solve: intrinsics, warp, and the usable views' poses and points.
struct Problem {
  std::array<double, kIntr> intrinsics{};
  std::array<double, kWarp> warp{};
  std::vector<int> view;  // input view index of each usable view
  std::vector<std::array<double, kPose>> poses;
  std::vector<ViewPoints> points;
  std::vector<bool> free;  // per camera.h parameter: estimated
  bool fix_aspect = false;
  double aspect = 1.0;
  bool board_warp = false;

  int FreeIntrinsics() const { return static_cast<int>(std::count(free.begin(), free.end(), true)); }
  int NumPoints() const {
    int n = 0;
    for (const ViewPoints& p : points) n += p.size();
    return n;
  }
  Intrinsics Camera(int width, int height) const {
    Intrinsics c;
    IntrinsicParameters p;
    std::copy(intrinsics.begin(), intrinsics.end(), p.begin());
    if (fix_aspect) p[1] = p[0] * aspect;
    c.SetParameters(p);
    c.width_px = width;
    c.height_px = height;
    return c;
  }
};

struct SolveSummary {
  int iterations = 0;
  bool usable = false;
  std::string message;
};

SolveSummary Solve(Problem* problem, const std::vector<bool>& free, int max_iterations, int threads) {
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem ceres_problem(problem_options);
  auto* ordering = new ceres::ParameterBlockOrdering;
  for (size_t v = 0; v < problem->points.size(); ++v) {
    ceres_problem.AddResidualBlock(new ViewCost(&problem->points[v], problem->fix_aspect, problem->aspect),
                                   nullptr, problem->intrinsics.data(), problem->poses[v].data(),
                                   problem->warp.data());
    ordering->AddElementToGroup(problem->poses[v].data(), 0);
  }
  ordering->AddElementToGroup(problem->intrinsics.data(), 1);
  ordering->AddElementToGroup(problem->warp.data(), 1);
  std::vector<int> constant;
  for (int i = 0; i < kIntr; ++i) {
    if (!free[i]) constant.push_back(i);
  }
  if (static_cast<int>(constant.size()) == kIntr) {
    ceres_problem.SetParameterBlockConstant(problem->intrinsics.data());
  } else if (!constant.empty()) {
    ceres_problem.SetManifold(problem->intrinsics.data(), new ceres::SubsetManifold(kIntr, constant));
  }
  if (!problem->board_warp) ceres_problem.SetParameterBlockConstant(problem->warp.data());
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;
  options.linear_solver_ordering.reset(ordering);
  options.max_num_iterations = max_iterations;
  // Far below any pixel noise: a relative cost change of 1e-12 moves no parameter by more than
  // ~1e-6 of its standard deviation.
  options.function_tolerance = 1e-12;
  options.gradient_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  // At most the machine's cores: Ceres bounds it so itself, but warns on stderr through glog.
  options.num_threads = std::max(1, std::min<int>(threads, static_cast<int>(std::thread::hardware_concurrency())));
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &ceres_problem, &summary);
  return {static_cast<int>(summary.iterations.size()), summary.IsSolutionUsable(), summary.message};
}

// Per view: J = d(whitened residuals) / d(intrinsics 12, pose 6, warp 2) and the residuals.
struct ViewJacobian {
  Eigen::Matrix<double, Eigen::Dynamic, kIntr, Eigen::RowMajor> intrinsics;
  Eigen::Matrix<double, Eigen::Dynamic, kPose, Eigen::RowMajor> pose;
  Eigen::Matrix<double, Eigen::Dynamic, kWarp, Eigen::RowMajor> warp;
  Eigen::VectorXd residuals;
};

bool Linearize(const Problem& problem, size_t v, ViewJacobian* j) {
  const ViewCost cost(&problem.points[v], problem.fix_aspect, problem.aspect);
  const int rows = cost.num_residuals();
  j->intrinsics.resize(rows, kIntr);
  j->pose.resize(rows, kPose);
  j->warp.resize(rows, kWarp);
  j->residuals.resize(rows);
  const double* parameters[3] = {problem.intrinsics.data(), problem.poses[v].data(), problem.warp.data()};
  double* jacobians[3] = {j->intrinsics.data(), j->pose.data(), j->warp.data()};
  return cost.Evaluate(parameters, j->residuals.data(), jacobians);
}

// The global parameters g of the covariance: the free intrinsics, then the warp when fitted.
std::vector<int> GlobalColumns(const Problem& problem) {
  std::vector<int> columns;
  for (int i = 0; i < kIntr; ++i) {
    if (problem.free[i]) columns.push_back(i);
  }
  if (problem.board_warp) columns.insert(columns.end(), {kIntr, kIntr + 1});
  return columns;
}

std::string ColumnName(int column) {
  return column < kIntr ? IntrinsicParameterName(column) : (column == kIntr ? "warp_x" : "warp_y");
}

// The normal equations in Schur form: U (g x g), and per view W_i (g x 6) and V_i^-1.
struct Normal {
  std::vector<int> columns;
  Eigen::MatrixXd u, schur, schur_inverse;
  std::vector<Eigen::MatrixXd> w;
  std::vector<Eigen::Matrix<double, 6, 6>> v_inverse;
  double ssr = 0.0;
};

StatusOr<Normal> BuildNormal(const Problem& problem) {
  Normal normal;
  normal.columns = GlobalColumns(problem);
  const int g = static_cast<int>(normal.columns.size());
  normal.u = Eigen::MatrixXd::Zero(g, g);
  normal.schur = Eigen::MatrixXd::Zero(g, g);
  ViewJacobian j;
  for (size_t v = 0; v < problem.points.size(); ++v) {
    if (!Linearize(problem, v, &j)) {
      return Status::Error("a target point is behind the camera in view " + std::to_string(problem.view[v] + 1));
    }
    Eigen::MatrixXd jg(j.residuals.size(), g);
    for (int c = 0; c < g; ++c) {
      const int col = normal.columns[c];
      if (col < kIntr) {
        jg.col(c) = j.intrinsics.col(col);
      } else {
        jg.col(c) = j.warp.col(col - kIntr);
      }
    }
    const Eigen::Matrix<double, 6, 6> vv = j.pose.transpose() * j.pose;
    Eigen::Matrix<double, 6, 6> vi = vv.inverse();
    if (!vi.allFinite()) return Status::Error("the pose of view " + std::to_string(problem.view[v] + 1) + " is not determined");
    const Eigen::MatrixXd w = jg.transpose() * j.pose;
    normal.u += jg.transpose() * jg;
    normal.schur += jg.transpose() * jg - w * vi * w.transpose();
    normal.w.push_back(w);
    normal.v_inverse.push_back(vi);
    normal.ssr += j.residuals.squaredNorm();
  }
  // Observability: S in correlation form (unit diagonal); an eigenvalue below 1e-13 of the
  // largest is a direction the data do not determine. Exactly degenerate sets (every view
  // parallel to the image plane: focal length against distance) leave rounding, ~1e-16;
  // determined but strongly correlated sets stay far above: the real 9x6 set gives 7e-4 with
  // opencv5 and 2.5e-10 with opencv8 (numerator and denominator of the rational model nearly
  // cancel), a 100-degree synthetic lens with opencv8 7e-11.
  const Eigen::VectorXd d = normal.schur.diagonal();
  for (int c = 0; c < g; ++c) {
    if (!(d(c) > 0)) return Status::Error("the data cannot determine " + ColumnName(normal.columns[c]));
  }
  const Eigen::VectorXd scale = d.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd correlation = scale.asDiagonal() * normal.schur * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(correlation);
  if (eigen.info() != Eigen::Success || !(eigen.eigenvalues()(0) > 1e-13 * eigen.eigenvalues()(g - 1))) {
    std::string names;
    const Eigen::VectorXd null = eigen.eigenvectors().col(0);
    for (int c = 0; c < g; ++c) {
      if (std::abs(null(c)) > 0.25) names += (names.empty() ? "" : ", ") + ColumnName(normal.columns[c]);
    }
    return Status::Error("degenerate set of views: the data cannot determine " + names +
                         " (e.g. every view parallel to the image plane leaves the focal length "
                         "unobservable; tilt the target in some views)");
  }
  normal.schur_inverse = normal.schur.inverse();
  return normal;
}

// Homography target (X, Y) -> pixel of one view, or empty when the points are degenerate.
Eigen::Matrix3d Homography(const ViewPoints& p) {
  std::vector<cv::Point2d> from, to;
  for (int i = 0; i < p.size(); ++i) {
    from.emplace_back(p.xy_mm[i](0), p.xy_mm[i](1));
    to.emplace_back(p.pixels_px[i](0), p.pixels_px[i](1));
  }
  cv::Mat h;
  try {
    h = cv::findHomography(from, to, 0);
  } catch (const cv::Exception&) {
    return Eigen::Matrix3d::Zero();
  }
  if (h.empty()) return Eigen::Matrix3d::Zero();
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = h.at<double>(r, c);
  }
  return m;
}

// Zhang's constraints h1^T B h2 = 0, h1^T B h1 - h2^T B h2 = 0 for B = K^-T K^-1 (zero skew).
// With the principal point free: b = (B11, B22, B13, B23, B33) from the null vector. With it held
// at `centre`: (1/fx^2, 1/fy^2) by least squares on the shifted homographies (OpenCV's start).
struct Start {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  bool ok = false;
};

Start ZhangFull(const std::vector<Eigen::Matrix3d>& homographies) {
  Eigen::MatrixXd a(2 * homographies.size(), 5);
  auto v = [](const Eigen::Matrix3d& h, int i, int j) {
    const Eigen::Vector3d hi = h.col(i), hj = h.col(j);
    return Eigen::Matrix<double, 1, 5>(hi(0) * hj(0), hi(1) * hj(1), hi(2) * hj(0) + hi(0) * hj(2),
                                       hi(2) * hj(1) + hi(1) * hj(2), hi(2) * hj(2));
  };
  for (size_t k = 0; k < homographies.size(); ++k) {
    const Eigen::Matrix3d h = homographies[k] / homographies[k].norm();
    a.row(2 * k) = v(h, 0, 1);
    a.row(2 * k + 1) = v(h, 0, 0) - v(h, 1, 1);
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  const Eigen::VectorXd b = svd.matrixV().col(4);
  Start s;
  if (b(0) == 0 || b(1) == 0) return s;
  s.cx = -b(2) / b(0);
  s.cy = -b(3) / b(1);
  const double lambda = b(4) - b(2) * b(2) / b(0) - b(3) * b(3) / b(1);
  const double fx2 = lambda / b(0), fy2 = lambda / b(1);
  if (!(fx2 > 0) || !(fy2 > 0)) return s;
  s.fx = std::sqrt(fx2);
  s.fy = std::sqrt(fy2);
  s.ok = std::isfinite(s.fx) && std::isfinite(s.fy) && std::isfinite(s.cx) && std::isfinite(s.cy);
  return s;
}

Start ZhangCentred(const std::vector<Eigen::Matrix3d>& homographies, double cx, double cy, bool same_focal) {
  Eigen::Matrix3d shift = Eigen::Matrix3d::Identity();
  shift(0, 2) = -cx;
  shift(1, 2) = -cy;
  Eigen::MatrixXd a(2 * homographies.size(), 2);
  Eigen::VectorXd rhs(2 * homographies.size());
  for (size_t k = 0; k < homographies.size(); ++k) {
    Eigen::Matrix3d h = shift * homographies[k];
    h /= h.norm();
    const Eigen::Vector3d h1 = h.col(0), h2 = h.col(1);
    a.row(2 * k) << h1(0) * h2(0), h1(1) * h2(1);
    rhs(2 * k) = -h1(2) * h2(2);
    a.row(2 * k + 1) << h1(0) * h1(0) - h2(0) * h2(0), h1(1) * h1(1) - h2(1) * h2(1);
    rhs(2 * k + 1) = -(h1(2) * h1(2) - h2(2) * h2(2));
  }
  Start s;
  s.cx = cx;
  s.cy = cy;
  if (same_focal) {
    const Eigen::VectorXd col = a.col(0) + a.col(1);
    const double inv_f2 = col.dot(rhs) / col.squaredNorm();
    if (!(inv_f2 > 0)) return s;
    s.fx = s.fy = 1.0 / std::sqrt(inv_f2);
  } else {
    const Eigen::Vector2d x = a.colPivHouseholderQr().solve(rhs);
    if (!(x(0) > 0) || !(x(1) > 0)) return s;
    s.fx = 1.0 / std::sqrt(x(0));
    s.fy = 1.0 / std::sqrt(x(1));
  }
  s.ok = std::isfinite(s.fx) && std::isfinite(s.fy);
  return s;
}

// Each view's pose by the closed form at `camera`, and the RMS reprojection error of them all
// (infinite when a view has no pose).
double StartPoses(const Intrinsics& camera, Problem* problem) {
  double ssr = 0;
  int n = 0;
  for (size_t v = 0; v < problem->points.size(); ++v) {
    const ViewPoints& p = problem->points[v];
    PlanarTarget sub;
    sub.type = TargetType::kPoints;
    sub.points_mm = p.xy_mm;
    // The start `pose` uses: the one pose entry point with the closed form (estimator.h).
    StatusOr<PoseEstimate> s = EstimatePose(camera, sub, p.pixels_px, EstimatorOptionsFor(Estimator::kClosedForm));
    if (!s.ok()) return std::numeric_limits<double>::infinity();
    problem->poses[v] = internal::PoseParameters(s->camera_from_target);
    StatusOr<std::vector<Eigen::Vector2d>> projected = ProjectTarget(camera, s->camera_from_target, sub);
    if (!projected.ok()) return std::numeric_limits<double>::infinity();
    for (int i = 0; i < p.size(); ++i) ssr += ((*projected)[i] - p.pixels_px[i]).squaredNorm();
    n += p.size();
  }
  return std::sqrt(ssr / std::max(n, 1));
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

// mrcal-style projection uncertainty over a grid (see calibrate.h).
ProjectionUncertainty ProjectionUncertaintyGrid(const Problem& problem, const Normal& normal,
                                                const Intrinsics& camera, double sigma, double range_mm,
                                                int cols, int rows) {
  ProjectionUncertainty grid;
  grid.range_mm = range_mm;
  grid.cols = cols;
  grid.rows = rows;
  const bool infinite = !std::isfinite(range_mm);
  const int g = static_cast<int>(normal.columns.size());
  const int views = static_cast<int>(problem.poses.size());
  const IntrinsicParameters intrinsics = camera.Parameters();
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const Eigen::Vector2d q((c + 0.5) * camera.width_px / cols - 0.5, (r + 0.5) * camera.height_px / rows - 0.5);
      grid.pixels_px.push_back(q);
      StatusOr<Eigen::Vector2d> k = NormalizedFromPixel(camera, q);
      if (!k.ok()) {
        grid.sigma_px.push_back(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      Eigen::Vector3d p(k->x(), k->y(), 1.0);
      p = p.normalized() * (infinite ? 1.0 : range_mm);
      // dq / d(point 3, intrinsics 12) at p.
      using Jet = ceres::Jet<double, 3 + kIntr>;
      Jet pj[3], kj[kIntr];
      for (int i = 0; i < 3; ++i) pj[i] = Jet(p(i), i);
      for (int i = 0; i < kIntr; ++i) kj[i] = Jet(intrinsics[i], 3 + i);
      if (problem.fix_aspect) kj[1] = kj[0] * problem.aspect;
      const Eigen::Matrix<Jet, 2, 1> n(pj[0] / pj[2], pj[1] / pj[2]);
      const Eigen::Matrix<Jet, 2, 1> qj = PixelFromNormalized<Jet, Jet>(kj, n);
      Eigen::Matrix<double, 2, 3> dq_dp;
      Eigen::MatrixXd a_g = Eigen::MatrixXd::Zero(2, g);
      for (int axis = 0; axis < 2; ++axis) {
        dq_dp.row(axis) = qj(axis).v.head<3>().transpose();
        for (int col = 0; col < g; ++col) {
          if (normal.columns[col] < kIntr) a_g(axis, col) = qj(axis).v(3 + normal.columns[col]);
        }
      }
      // The point held in each view's frame, the camera-frame point the mean over views:
      // dp / d(pose_i) = (d(R_i p_i) / d rvec_i, I) / V (the translation drops out at infinity).
      // With a = (a_g, a_1 .. a_V), a^T Lambda^-1 a by the Schur blocks:
      //   (a_g - sum W_i V_i^-1 a_i)^T S^-1 (...) + sum a_i^T V_i^-1 a_i.
      Eigen::MatrixXd reduced = a_g;
      Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
      for (int v = 0; v < views; ++v) {
        const std::array<double, kPose>& x = problem.poses[v];
        Eigen::Matrix3d rotation;
        ceres::AngleAxisToRotationMatrix(x.data(), ceres::ColumnMajorAdapter3x3(rotation.data()));
        const Eigen::Vector3d t(x[3], x[4], x[5]);
        const Eigen::Vector3d p_view = rotation.transpose() * (infinite ? p : Eigen::Vector3d(p - t));
        using Jet3 = ceres::Jet<double, 3>;
        const Jet3 rv[3] = {Jet3(x[0], 0), Jet3(x[1], 1), Jet3(x[2], 2)};
        const Jet3 pv[3] = {Jet3(p_view(0)), Jet3(p_view(1)), Jet3(p_view(2))};
        Jet3 rotated[3];
        ceres::AngleAxisRotatePoint(rv, pv, rotated);
        Eigen::Matrix<double, 3, 6> dp = Eigen::Matrix<double, 3, 6>::Zero();
        for (int i = 0; i < 3; ++i) dp.block<1, 3>(i, 0) = rotated[i].v.transpose();
        if (!infinite) dp.block<3, 3>(0, 3).setIdentity();
        const Eigen::Matrix<double, 2, 6> a_v = dq_dp * dp / views;
        const Eigen::Matrix<double, 6, 2> vi_a = normal.v_inverse[v] * a_v.transpose();
        reduced -= (normal.w[v] * vi_a).transpose();
        covariance += a_v * vi_a;
      }
      covariance += reduced * normal.schur_inverse * reduced.transpose();
      covariance *= sigma * sigma;
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(covariance);
      grid.sigma_px.push_back(std::sqrt(std::max(0.0, eigen.eigenvalues()(1))));
    }
  }
  return grid;
}

// Whitened residual norms of every point, per view.
std::vector<std::vector<double>> ResidualNorms(const Problem& problem) {
  std::vector<std::vector<double>> norms;
  for (size_t v = 0; v < problem.points.size(); ++v) {
    const ViewCost cost(&problem.points[v], problem.fix_aspect, problem.aspect);
    std::vector<double> r(cost.num_residuals());
    const double* parameters[3] = {problem.intrinsics.data(), problem.poses[v].data(), problem.warp.data()};
    std::vector<double> n(problem.points[v].size(), std::numeric_limits<double>::infinity());
    if (cost.Evaluate(parameters, r.data(), nullptr)) {
      for (size_t i = 0; i < n.size(); ++i) n[i] = std::hypot(r[2 * i], r[2 * i + 1]);
    }
    norms.push_back(n);
  }
  return norms;
}

double SquaredSum(const std::vector<std::vector<double>>& norms) {
  double ssr = 0;
  for (const auto& view : norms) {
    for (double n : view) ssr += n * n;
  }
  return ssr;
}

// The views' usable points (with mrcal's warp basis over the board's extent) into `problem`,
// each input view's status into `out`; the homography of each usable view.
// A view's points must span at least this (px): fewer cannot hold four resolved detections, and
// the corners of a whole image scaled by 1e-9 were taken for a camera of fx = 5e-7 px.
constexpr double kMinViewSpanPx = 4.0;
// Two views whose every point agrees within this (px) are one image read twice: detections of
// two exposures differ by their noise, at least 0.01 px for any detector.
constexpr double kSameViewPx = 1e-3;

// The index in problem->points of a used view with the same detections as `p`, or -1.
int SameDetections(const Problem& problem, const ViewPoints& p) {
  for (size_t u = 0; u < problem.points.size(); ++u) {
    const ViewPoints& q = problem.points[u];
    if (q.index != p.index) continue;
    bool same = true;
    for (int i = 0; same && i < p.size(); ++i) same = (q.pixels_px[i] - p.pixels_px[i]).cwiseAbs().maxCoeff() <= kSameViewPx;
    if (same) return static_cast<int>(u);
  }
  return -1;
}

std::vector<Eigen::Matrix3d> CollectViews(const PlanarTarget& target, const std::vector<CalibrationView>& views,
                                          Problem* problem, std::vector<CalibratedView>* out_views) {
  Eigen::Vector2d lo = target.points_mm[0], hi = target.points_mm[0];
  for (const Eigen::Vector2d& p : target.points_mm) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector2d half = ((hi - lo) / 2).cwiseMax(1e-300);
  const Eigen::Vector2d mid = (hi + lo) / 2;
  out_views->resize(views.size());
  std::vector<Eigen::Matrix3d> homographies;
  for (size_t v = 0; v < views.size(); ++v) {
    const CalibrationView& in = views[v];
    CalibratedView& out = (*out_views)[v];
    out.name = in.name;
    out.status = in.status;
    out.message = in.message;
    if (in.status != "ok") continue;
    out.status = "not_used";
    out.residuals_px.assign(target.size(), Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN()));
    out.points_px = out.residuals_px;
    if (static_cast<int>(in.pixels_px.size()) != target.size()) {
      out.message = "has " + std::to_string(in.pixels_px.size()) + " points, the target " + std::to_string(target.size());
      continue;
    }
    if (!in.relative_sigma.empty() && in.relative_sigma.size() != in.pixels_px.size()) {
      out.message = "relative sigmas do not match the points";
      continue;
    }
    ViewPoints p;
    for (int i = 0; i < target.size(); ++i) {
      const double s = in.relative_sigma.empty() ? 1.0 : in.relative_sigma[i];
      if (!(s > 0) || !std::isfinite(s) || !in.pixels_px[i].allFinite()) continue;
      const Eigen::Vector2d xr = (target.points_mm[i] - mid).cwiseQuotient(half);
      p.index.push_back(i);
      p.xy_mm.push_back(target.points_mm[i]);
      p.warp_basis.emplace_back(1 - xr(0) * xr(0), 1 - xr(1) * xr(1));
      p.pixels_px.push_back(in.pixels_px[i]);
      p.inverse_sigma.push_back(1.0 / s);
    }
    if (p.size() < 4) {
      out.message = "fewer than 4 usable points";
      continue;
    }
    Eigen::Vector2d lo_px = p.pixels_px[0], hi_px = p.pixels_px[0];
    for (const Eigen::Vector2d& x : p.pixels_px) {
      lo_px = lo_px.cwiseMin(x);
      hi_px = hi_px.cwiseMax(x);
    }
    if ((hi_px - lo_px).maxCoeff() < kMinViewSpanPx) {
      out.message = "its " + std::to_string(p.size()) + " points span only " + FormatNumber((hi_px - lo_px).maxCoeff(), 3) +
                    " px: no detector resolves them within " + FormatNumber(kMinViewSpanPx) + " px (are they in pixels?)";
      continue;
    }
    if (const int copy = SameDetections(*problem, p); copy >= 0) {
      out.message = "the same detections as " + views[problem->view[copy]].name +
                    " (a copy of one view adds no information, and would count its noise twice)";
      continue;
    }
    const Eigen::Matrix3d h = Homography(p);
    if (h.isZero()) {
      out.message = "degenerate points (collinear?): no homography";
      continue;
    }
    out.used = true;
    out.status = "ok";
    problem->view.push_back(static_cast<int>(v));
    problem->points.push_back(std::move(p));
    homographies.push_back(h);
  }
  return homographies;
}

// The start: Zhang with the principal point free and at the centre (the better one is kept), or
// the given intrinsics; each view's pose by the closed form at it. Names the start in *name.
Status ChooseStart(const CalibrateOptions& options, const std::vector<Eigen::Matrix3d>& homographies, int width_px,
                   int height_px, Problem* problem, std::string* start_name) {
  const int model_size = static_cast<int>(ModelParameters(options.model).size());
  const double cx0 = (width_px - 1) / 2.0, cy0 = (height_px - 1) / 2.0;
  std::vector<std::pair<std::string, Start>> starts;
  if (!options.fix_principal_point) starts.emplace_back("zhang", ZhangFull(homographies));
  starts.emplace_back("zhang_centred_principal_point", ZhangCentred(homographies, cx0, cy0, options.fix_aspect_ratio));
  double best_rms = std::numeric_limits<double>::infinity();
  Problem best = *problem;
  if (options.initial) {
    starts.clear();
    Problem candidate = *problem;
    const IntrinsicParameters p = options.initial->Parameters();
    std::copy(p.begin(), p.end(), candidate.intrinsics.begin());
    if (options.fix_principal_point) {
      candidate.intrinsics[2] = cx0;
      candidate.intrinsics[3] = cy0;
    }
    for (int i = 4; i < kIntr; ++i) {  // distortion outside the model or held: zero
      if (!problem->free[i] && (i >= static_cast<int>(model_size) ||
                               (options.zero_tangent && (i == 6 || i == 7)))) {
        candidate.intrinsics[i] = 0.0;
      }
    }
    candidate.aspect = p[1] / p[0];
    best_rms = StartPoses(candidate.Camera(width_px, height_px), &candidate);
    best = std::move(candidate);
    *start_name = "given";
  }
  for (auto& [name, start] : starts) {
    if (!start.ok) continue;
    if (options.fix_aspect_ratio) start.fx = start.fy = (start.fx + start.fy) / 2;
    // A principal point outside the image is not a start worth refining.
    if (start.cx < 0 || start.cx > width_px - 1 || start.cy < 0 || start.cy > height_px - 1) continue;
    Problem candidate = *problem;
    candidate.intrinsics.fill(0.0);
    candidate.intrinsics[0] = start.fx;
    candidate.intrinsics[1] = start.fy;
    candidate.intrinsics[2] = start.cx;
    candidate.intrinsics[3] = start.cy;
    candidate.aspect = start.fy / start.fx;
    const double rms = StartPoses(candidate.Camera(width_px, height_px), &candidate);
    if (rms < best_rms) {
      best_rms = rms;
      best = std::move(candidate);
      *start_name = name;
    }
  }
  if (!std::isfinite(best_rms)) {
    return Status::Error("degenerate set of views: the homographies do not determine the focal length fx, fy "
                         "(every view parallel to the image plane? tilt the target in some views)");
  }
  *problem = std::move(best);
  return Status::Ok();
}

// Outlier passes: points beyond K sigma leave the solve (listed per view), which is re-solved,
// until none is left or the passes run out. A view left with fewer than 4 points leaves too.
Status RejectOutliers(const CalibrateOptions& options, int n_global, Problem* problem, Calibration* result,
                      const std::function<Status()>& solve) {
  auto dof = [&] { return 2 * problem->NumPoints() - n_global - kPose * static_cast<int>(problem->points.size()); };
    for (int pass = 0; pass < options.max_outlier_passes; ++pass) {
      const std::vector<std::vector<double>> norms = ResidualNorms(*problem);
      if (dof() <= 0) break;
      const double sigma = options.pixel_sigma_px > 0 ? 1.0 : std::sqrt(SquaredSum(norms) / dof());
      // With a given sigma the whitened residuals are in px: compare with K * sigma px.
      const double limit = options.outlier_sigma * (options.pixel_sigma_px > 0 ? options.pixel_sigma_px : sigma);
      int dropped = 0;
      for (size_t v = 0; v < problem->points.size(); ++v) {
        ViewPoints& p = problem->points[v];
        ViewPoints kept;
        for (int i = 0; i < p.size(); ++i) {
          if (norms[v][i] > limit) {
            result->views[problem->view[v]].outliers.push_back(p.index[i]);
            ++dropped;
            continue;
          }
          kept.index.push_back(p.index[i]);
          kept.xy_mm.push_back(p.xy_mm[i]);
          kept.warp_basis.push_back(p.warp_basis[i]);
          kept.pixels_px.push_back(p.pixels_px[i]);
          kept.inverse_sigma.push_back(p.inverse_sigma[i]);
        }
        p = std::move(kept);
      }
      // A view left with fewer than 4 points no longer fixes its pose: it leaves the solve.
      for (size_t v = problem->points.size(); v-- > 0;) {
        if (problem->points[v].size() >= 4) continue;
        CalibratedView& out = result->views[problem->view[v]];
        out.used = false;
        out.status = "not_used";
        out.message = "fewer than 4 points left after outlier rejection";
        problem->points.erase(problem->points.begin() + v);
        problem->poses.erase(problem->poses.begin() + v);
        problem->view.erase(problem->view.begin() + v);
      }
      if (problem->points.size() < 3) return Status::Error("fewer than 3 views left after outlier rejection");
      result->n_outliers += dropped;
      if (dropped == 0) break;
      if (Status s = solve(); !s.ok()) return s;
    }
  return Status::Ok();
}

// Per view: pose, its covariance with the intrinsics' share, residuals in px; the RMS.
void FillViews(const Problem& problem, const Normal& normal, double s2, Calibration* result) {
  double ssr_px = 0;
  ViewJacobian j;
  for (size_t v = 0; v < problem.points.size(); ++v) {
    CalibratedView& out = result->views[problem.view[v]];
    const std::array<double, kPose>& x = problem.poses[v];
    const Eigen::Vector3d rvec(x[0], x[1], x[2]);
    out.camera_from_target = {RotationFromRvec(rvec), Eigen::Vector3d(x[3], x[4], x[5])};
    const Eigen::Matrix<double, 6, 6>& vi = normal.v_inverse[v];
    const Eigen::MatrixXd wv = normal.w[v].transpose();  // 6 x g
    const Matrix6d cov_pose = s2 * (vi + vi * wv * normal.schur_inverse * wv.transpose() * vi);
    const Matrix6d a = PoseQuantitiesJacobian(out.camera_from_target);
    out.covariance = a * cov_pose * a.transpose();
    Linearize(problem, v, &j);
    const ViewPoints& p = problem.points[v];
    double view_ssr = 0;
    for (int i = 0; i < p.size(); ++i) {
      const Eigen::Vector2d r = j.residuals.segment<2>(2 * i) / p.inverse_sigma[i];
      out.residuals_px[p.index[i]] = r;
      out.points_px[p.index[i]] = p.pixels_px[i];
      view_ssr += r.squaredNorm();
    }
    out.n_points = p.size();
    out.rms_px = std::sqrt(view_ssr / p.size());
    ssr_px += view_ssr;
    if (!out.outliers.empty()) {
      out.message = std::to_string(out.outliers.size()) + " outlier" + (out.outliers.size() == 1 ? "" : "s") + " dropped (points";
      for (int i : out.outliers) out.message += " " + std::to_string(i + 1);
      out.message += ")";
    }
  }
  result->rms_px = std::sqrt(ssr_px / result->n_points);

}

// Per camera.h parameter: estimated (in the model, not held by a flag or by name).
std::vector<bool> FreeParameters(const CalibrateOptions& options) {
  std::vector<bool> free(kIntr, false);
  for (int i : ModelParameters(options.model)) free[i] = true;
  if (options.fix_aspect_ratio) free[1] = false;  // fy = aspect fx
  if (options.fix_principal_point) free[2] = free[3] = false;
  if (options.zero_tangent) free[6] = free[7] = false;
  for (const std::string& name : options.fixed) free[IntrinsicParameterIndex(name)] = false;
  return free;
}

// sigma^2 S^-1 into the intrinsics' (camera.h order) and the warp's covariance.
void FillCovariance(const Problem& problem, const Normal& normal, double s2, Calibration* result) {
  const Eigen::MatrixXd cov_g = s2 * normal.schur_inverse;
  const std::vector<int>& columns = normal.columns;
  for (size_t a = 0; a < columns.size(); ++a) {
    for (size_t b = 0; b < columns.size(); ++b) {
      if (columns[a] < kIntr && columns[b] < kIntr) {
        result->covariance(columns[a], columns[b]) = cov_g(a, b);
      } else if (columns[a] >= kIntr && columns[b] >= kIntr) {
        result->board_warp_covariance(columns[a] - kIntr, columns[b] - kIntr) = cov_g(a, b);
      }
    }
  }
  if (problem.fix_aspect) {  // fy = aspect * fx
    result->covariance.row(1) = problem.aspect * result->covariance.row(0);
    result->covariance.col(1) = problem.aspect * result->covariance.col(0);
  }
  for (int i : result->parameters) result->free.push_back(problem.free[i]);
  if (problem.fix_aspect) result->free[1] = true;  // estimated, through fx
}

}  // namespace

constexpr NamedValue<CameraModel> kCameraModelNames[] = {
    {CameraModel::kPinhole, "pinhole"},
    {CameraModel::kOpenCv4, "opencv4"},
    {CameraModel::kOpenCv5, "opencv5"},
    {CameraModel::kOpenCv8, "opencv8"},
};

const char* CameraModelName(CameraModel value) { return NameOf(kCameraModelNames, value); }

StatusOr<CameraModel> ParseCameraModel(const std::string& name) { return ParseName(kCameraModelNames, name, "camera model"); }

std::vector<int> ModelParameters(CameraModel model) {
  const int count = model == CameraModel::kPinhole ? 4 : model == CameraModel::kOpenCv4 ? 8
                    : model == CameraModel::kOpenCv5 ? 9 : 12;
  std::vector<int> indices(count);
  std::iota(indices.begin(), indices.end(), 0);
  return indices;
}

Status CalibrateOptions::Validate() const {
  if (!(outlier_sigma >= 0) || !std::isfinite(outlier_sigma)) return Status::Error("outlier sigma must be >= 0 (0: off)");
  if (outlier_sigma > 0 && outlier_sigma < 1) return Status::Error("outlier sigma must be at least 1 (or 0: off)");
  if (max_outlier_passes < 1 || max_outlier_passes > 100) return Status::Error("outlier passes must be in 1..100");
  if (Status s = CheckPixelSigma(pixel_sigma_px, "pixel sigma"); !s.ok()) return s;
  if (max_iterations < 1 || max_iterations > 100000) return Status::Error("max iterations must be in 1..100000");
  if (threads < 1 || threads > 256) return Status::Error("threads must be in 1..256");
  if (uncertainty_grid_cols < 1 || uncertainty_grid_rows < 1 || uncertainty_grid_cols > 1000 ||
      uncertainty_grid_rows > 1000) {
    return Status::Error("uncertainty grid must have 1..1000 cells per axis");
  }
  if (!(uncertainty_range_mm >= 0)) return Status::Error("uncertainty range must be >= 0 mm (0: median view range)");
  if (initial) {
    if (Status s = initial->Validate(); !s.ok()) return Status::Error("initial intrinsics: " + s.message());
  }
  const std::vector<int> model_parameters = ModelParameters(model);
  for (const std::string& name : fixed) {
    const int index = IntrinsicParameterIndex(name);
    if (index < 0) return Status::Error("cannot fix '" + name + "': not a parameter name (fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6)");
    if (index >= static_cast<int>(model_parameters.size())) {
      return Status::Error("cannot fix '" + name + "': the " + CameraModelName(model) + " model has no such parameter");
    }
  }
  return Status::Ok();
}

std::pair<double, double> ProjectionUncertainty::Range() const {
  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  for (double v : sigma_px) {
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  return {lo, hi};
}

Eigen::VectorXd Calibration::StdDev() const {
  Eigen::VectorXd s(parameters.size());
  for (size_t i = 0; i < parameters.size(); ++i) s(i) = std::sqrt(std::max(0.0, covariance(parameters[i], parameters[i])));
  return s;
}

CameraCalibrationInfo Calibration::Info() const {
  CameraCalibrationInfo info;
  info.model = CameraModelName(model);
  info.avg_reprojection_error_px = rms_px;
  info.pixel_sigma_px = sigma_px;
  info.n_points = n_points;
  for (const CalibratedView& v : views) info.n_views += v.used ? 1 : 0;
  const int n = static_cast<int>(parameters.size());
  info.intrinsics_covariance.resize(n, n);
  for (int i = 0; i < n; ++i) {
    info.intrinsics_names.push_back(IntrinsicParameterName(parameters[i]));
    for (int j = 0; j < n; ++j) info.intrinsics_covariance(i, j) = covariance(parameters[i], parameters[j]);
  }
  return info;
}

namespace {

Status CheckImageSize(int width_px, int height_px) {
  if (width_px <= 0 || height_px <= 0 || width_px > kMaxImagePixels || height_px > kMaxImagePixels ||
      static_cast<long long>(width_px) * height_px > kMaxImagePixels) {
    return Status::Error("image size " + std::to_string(width_px) + "x" + std::to_string(height_px) +
                         " px: each side must be positive and the image at most " + std::to_string(kMaxImagePixels) +
                         " px");
  }
  return Status::Ok();
}

// A point may lie this far (px) beyond the image's edge: sub-pixel refinement moves a corner by
// a fraction of a pixel; a point further out was measured in another image size or unit.
constexpr double kImageMarginPx = 1.0;

// Every point a view uses lies on the image (pixel centres at integers: the image covers
// [-0.5, width - 0.5] x [-0.5, height - 0.5]), within kImageMarginPx.
Status CheckPointsInImage(const std::vector<CalibrationView>& views, int width_px, int height_px) {
  const double lo = -0.5 - kImageMarginPx;
  for (const CalibrationView& view : views) {
    if (view.status != "ok") continue;
    for (size_t i = 0; i < view.pixels_px.size(); ++i) {
      const Eigen::Vector2d& x = view.pixels_px[i];
      const bool used = view.relative_sigma.empty() || (i < view.relative_sigma.size() && view.relative_sigma[i] > 0);
      if (!used || !x.allFinite()) continue;
      if (x(0) < lo || x(1) < lo || x(0) > width_px - 0.5 + kImageMarginPx || x(1) > height_px - 0.5 + kImageMarginPx) {
        return Status::Error(view.name + ": point " + std::to_string(i + 1) + " at (" + FormatNumber(x(0), 6) + ", " +
                             FormatNumber(x(1), 6) + ") px is outside the " + std::to_string(width_px) + "x" +
                             std::to_string(height_px) + " px image (by more than " + FormatNumber(kImageMarginPx) +
                             " px): is the image size right, and are the points in pixels?");
      }
    }
  }
  return Status::Ok();
}

}  // namespace

namespace {

StatusOr<Calibration> CalibrateOrThrow(const PlanarTarget& target, int width_px, int height_px,
                                const std::vector<CalibrationView>& views, const CalibrateOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  if (Status s = CheckImageSize(width_px, height_px); !s.ok()) return s;
  if (Status s = CheckPointsInImage(views, width_px, height_px); !s.ok()) return s;
  using Clock = std::chrono::steady_clock;
  const Clock::time_point started = Clock::now();
  auto seconds = [](Clock::time_point from) { return std::chrono::duration<double>(Clock::now() - from).count(); };
  if (target.size() < 4) return Status::Error("the target has fewer than 4 points");
  for (int i = 0; i < target.size(); ++i) {
    if (!target.points_mm[i].allFinite()) return Status::Error("target point " + std::to_string(i + 1) + " is not finite");
  }
  Calibration result;
  result.model = options.model;
  result.parameters = ModelParameters(options.model);

  Problem problem;
  problem.free = FreeParameters(options);
  problem.fix_aspect = options.fix_aspect_ratio;
  if (problem.FreeIntrinsics() == 0) {
    return Status::Error(std::string("every parameter of the ") + CameraModelName(options.model) +
                         " model is held fixed: nothing to calibrate");
  }

  const std::vector<Eigen::Matrix3d> homographies = CollectViews(target, views, &problem, &result.views);
  const int usable = static_cast<int>(problem.points.size());
  if (usable < 3) {
    std::string why;
    for (const CalibratedView& v : result.views) {
      if (!v.used && v.status == "not_used") {
        why = " (" + v.name + ": " + v.message + ")";
        break;
      }
    }
    return Status::Error("only " + std::to_string(usable) + " usable view" + (usable == 1 ? "" : "s") +
                         " of " + std::to_string(views.size()) + ": calibration needs at least 3" + why);
  }
  problem.poses.resize(usable);

  if (Status s = ChooseStart(options, homographies, width_px, height_px, &problem, &result.start); !s.ok()) return s;

  // The solve: the rational model in two stages, then the warp, then the outlier passes.
  auto solve = [&](const std::vector<bool>& free) -> Status {
    const SolveSummary s = Solve(&problem, free, options.max_iterations, options.threads);
    result.iterations += s.iterations;
    if (!s.usable) return Status::Error("the solver failed: " + s.message);
    return Status::Ok();
  };
  if (options.model == CameraModel::kOpenCv8) {
    std::vector<bool> stage = problem.free;
    for (int i = 8; i < kIntr; ++i) stage[i] = false;
    if (Status s = solve(stage); !s.ok()) return s;
  }
  if (Status s = solve(problem.free); !s.ok()) return s;
  if (options.board_warp) {
    result.rms_without_warp_px = std::sqrt(SquaredSum(ResidualNorms(problem)) / problem.NumPoints());
    problem.board_warp = true;
    if (Status s = solve(problem.free); !s.ok()) return s;
  }
  const int n_global = problem.FreeIntrinsics() + (problem.board_warp ? kWarp : 0);
  if (options.outlier_sigma > 0) {
    if (Status s = RejectOutliers(options, n_global, &problem, &result, [&] { return solve(problem.free); }); !s.ok()) {
      return s;
    }
  }

  // The uncertainty.
  result.solve_seconds = seconds(started);
  const Clock::time_point uncertainty_started = Clock::now();
  StatusOr<Normal> normal = BuildNormal(problem);
  if (!normal.ok()) return normal.status();
  result.n_points = problem.NumPoints();
  result.n_parameters = n_global + kPose * static_cast<int>(problem.points.size());
  result.degrees_of_freedom = 2 * result.n_points - result.n_parameters;
  const double ssr = normal->ssr;  // whitened
  if (options.pixel_sigma_px > 0) {
    result.sigma_px = options.pixel_sigma_px;
  } else {
    if (result.degrees_of_freedom <= 0) {
      return Status::Error("cannot estimate the pixel sigma: " + std::to_string(result.degrees_of_freedom) +
                           " degrees of freedom (give a pixel sigma or more views)");
    }
    result.sigma_px = std::sqrt(ssr / result.degrees_of_freedom);
    result.sigma_estimated = true;
  }
  const double s2 = result.sigma_px * result.sigma_px;
  FillCovariance(problem, *normal, s2, &result);
  result.camera = problem.Camera(width_px, height_px);
  if (Status s = result.camera.Validate(); !s.ok()) {
    return Status::Error("the calibrated camera is not a camera: " + s.message() +
                         " (are the points in pixels, of images of this size?)");
  }
  result.board_warp_mm = Eigen::Vector2d(problem.warp[0], problem.warp[1]);
  FillViews(problem, *normal, s2, &result);
  std::vector<double> ranges;
  for (const CalibratedView& v : result.views) {
    if (v.used) ranges.push_back(v.camera_from_target.translation_mm.norm());
  }

  const double range = options.uncertainty_range_mm > 0 ? options.uncertainty_range_mm : Median(ranges);
  for (double r : {range, std::numeric_limits<double>::infinity()}) {
    result.projection_uncertainty.push_back(ProjectionUncertaintyGrid(
        problem, *normal, result.camera, result.sigma_px, r, options.uncertainty_grid_cols,
        options.uncertainty_grid_rows));
  }
  result.uncertainty_seconds = seconds(uncertainty_started);
  return result;
}

}  // namespace

StatusOr<Calibration> Calibrate(const PlanarTarget& target, int width_px, int height_px,
                                const std::vector<CalibrationView>& views, const CalibrateOptions& options) {
  return NoThrow("calibration", [&]() -> StatusOr<Calibration> {
    return CalibrateOrThrow(target, width_px, height_px, views, options);
  });
}

std::string CalibrationViewsCsv(const Calibration& c) {
  std::ostringstream out;
  out << kCalibrationCsvHeader << "\n";
  for (const CalibratedView& v : c.views) {
    out << CsvField(v.name) << ',' << v.status << ',' << v.n_points << ',' << v.outliers.size() << ',';
    if (v.used) {
      const Attitude a = v.camera_from_target.attitude();
      const Eigen::Vector3d& t = v.camera_from_target.translation_mm;
      out << FormatNumber(v.rms_px) << ',' << FormatNumber(DegFromRad(a.azimuth_rad)) << ','
          << FormatNumber(DegFromRad(a.pitch_rad)) << ',' << FormatNumber(DegFromRad(a.roll_rad)) << ','
          << FormatNumber(t(0)) << ',' << FormatNumber(t(1)) << ',' << FormatNumber(t(2));
    } else {
      out << ",,,,,,";
    }
    out << ',' << CsvField(v.message) << "\n";
  }
  return out.str();
}

}  // namespace p4pcal
