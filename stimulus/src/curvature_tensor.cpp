#include "persuade/stimulus/curvature_tensor.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace persuade::stimulus {
namespace {

using V3 = Eigen::Vector3d;

V3 row(const filter::Vertices& V, int i) {
  return V.row(i).transpose();
}
Vec3 to_vec(const V3& v) {
  return {v.x(), v.y(), v.z()};
}
V3 to_eigen(const Vec3& v) {
  return {v.x, v.y, v.z};
}

/// A tangent frame (u, v) with normal n = u x v.
struct Frame {
  V3 u, v, n;
};

/// Rotates (u, v) of `from` about the axis from.n x to_normal so that its
/// normal becomes to_normal: the frame is carried onto the other tangent plane.
Frame carry_frame(const Frame& from, const V3& to_normal) {
  const double c = from.n.dot(to_normal);
  if (c <= -1.0 + 1e-12) return {-from.u, -from.v, to_normal};
  const V3 axis = from.n.cross(to_normal);
  // Rodrigues with the unnormalised axis: R x = c x + axis x x + axis(axis.x)/(1+c).
  const auto rotate = [&](const V3& x) {
    return (c * x + axis.cross(x) + axis * (axis.dot(x) / (1.0 + c))).eval();
  };
  return {rotate(from.u), rotate(from.v), to_normal};
}

/// Second fundamental form (e f; f g) in some frame.
struct Form2 {
  double e = 0, f = 0, g = 0;
};

/// Re-expresses a form given in frame `src` in the frame (u, v) lying in the
/// same plane: p = (u.src.u, u.src.v), q = (v.src.u, v.src.v).
Form2 reexpress(const Form2& s, const Frame& src, const V3& u, const V3& v) {
  const double a = u.dot(src.u), b = u.dot(src.v), c = v.dot(src.u), d = v.dot(src.v);
  return {a * a * s.e + 2 * a * b * s.f + b * b * s.g,
          a * c * s.e + (a * d + b * c) * s.f + b * d * s.g,
          c * c * s.e + 2 * c * d * s.f + d * d * s.g};
}

/// Symmetric 3-tensor in 2-D: C000 = a, C001 = b, C011 = c, C111 = d.
struct Form3 {
  double a = 0, b = 0, c = 0, d = 0;
};

double contract(const Form3& t, const Eigen::Vector2d& p, const Eigen::Vector2d& q,
                const Eigen::Vector2d& r) {
  const double coefficient[2][2][2] = {{{t.a, t.b}, {t.b, t.c}}, {{t.b, t.c}, {t.c, t.d}}};
  double sum = 0;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) sum += p[i] * q[j] * r[k] * coefficient[i][j][k];
  return sum;
}

Form3 reexpress(const Form3& t, const Frame& src, const V3& u, const V3& v) {
  const Eigen::Vector2d p(u.dot(src.u), u.dot(src.v)), q(v.dot(src.u), v.dot(src.v));
  return {contract(t, p, p, p), contract(t, p, p, q), contract(t, p, q, q), contract(t, q, q, q)};
}

std::vector<V3> vertex_normals(const filter::Mesh& mesh) {
  std::vector<V3> normals(std::size_t(mesh.vertex_count()), V3::Zero());
  for (Eigen::Index f = 0; f < mesh.face_count(); ++f) {
    for (int corner = 0; corner < 3; ++corner) {
      const int i = mesh.F(f, corner), j = mesh.F(f, (corner + 1) % 3),
                k = mesh.F(f, (corner + 2) % 3);
      const V3 a = row(mesh.V, j) - row(mesh.V, i), b = row(mesh.V, k) - row(mesh.V, i);
      const double weight = a.squaredNorm() * b.squaredNorm();
      // Max (1999): the weight 1/(|a|^2 |b|^2) makes the normal exact on spheres.
      if (weight > 0) normals[std::size_t(i)] += a.cross(b) / weight;
    }
  }
  for (auto& n : normals) {
    const double length = n.norm();
    n = length > 0 ? V3(n / length) : V3(0, 0, 1);
  }
  return normals;
}

/// Voronoi area of each corner of a triangle (Meyer et al. 2003 mixed areas).
Eigen::Vector3d corner_areas(const V3 p[3]) {
  const V3 e[3] = {p[2] - p[1], p[0] - p[2], p[1] - p[0]};  // e[i] opposite corner i
  const double area = 0.5 * e[0].cross(e[1]).norm();
  if (area <= 0) return Eigen::Vector3d::Zero();
  const double l2[3] = {e[0].squaredNorm(), e[1].squaredNorm(), e[2].squaredNorm()};
  // Barycentric weights of the circumcentre.
  const double w[3] = {l2[0] * (l2[1] + l2[2] - l2[0]), l2[1] * (l2[2] + l2[0] - l2[1]),
                       l2[2] * (l2[0] + l2[1] - l2[2])};
  Eigen::Vector3d result;
  if (w[0] <= 0) {
    result << 0.5 * area, 0.25 * area, 0.25 * area;
  } else if (w[1] <= 0) {
    result << 0.25 * area, 0.5 * area, 0.25 * area;
  } else if (w[2] <= 0) {
    result << 0.25 * area, 0.25 * area, 0.5 * area;
  } else {
    const double scale = 0.5 * area / (w[0] + w[1] + w[2]);
    result << scale * (w[1] + w[2]), scale * (w[2] + w[0]), scale * (w[0] + w[1]);
  }
  return result;
}

struct FaceGeometry {
  Frame frame;
  V3 edge[3];  ///< edge[i] = p[(i+2)%3] - p[(i+1)%3], opposite corner i
  Eigen::Vector3d corner_area;
};

FaceGeometry face_geometry(const filter::Mesh& mesh, Eigen::Index f) {
  FaceGeometry g;
  V3 p[3];
  for (int c = 0; c < 3; ++c) p[c] = row(mesh.V, mesh.F(f, c));
  for (int i = 0; i < 3; ++i) g.edge[i] = p[(i + 2) % 3] - p[(i + 1) % 3];
  const V3 n = g.edge[0].cross(g.edge[1]);
  g.frame.n = n.norm() > 0 ? V3(n.normalized()) : V3(0, 0, 1);
  g.frame.u = g.edge[0].norm() > 0 ? V3(g.edge[0].normalized()) : V3(1, 0, 0);
  g.frame.v = g.frame.n.cross(g.frame.u);
  g.corner_area = corner_areas(p);
  return g;
}

Frame initial_vertex_frame(const V3& n) {
  const V3 helper = std::abs(n.x()) < 0.9 ? V3(1, 0, 0) : V3(0, 1, 0);
  const V3 u = n.cross(helper).normalized();
  return {u, n.cross(u), n};
}

}  // namespace

std::vector<VertexCurvature> compute_curvature_tensors(const filter::Mesh& mesh) {
  const auto nv = std::size_t(mesh.vertex_count());
  const Eigen::Index nf = mesh.face_count();
  const std::vector<V3> normals = vertex_normals(mesh);
  std::vector<Frame> frames(nv);
  for (std::size_t i = 0; i < nv; ++i) frames[i] = initial_vertex_frame(normals[i]);

  std::vector<FaceGeometry> faces(static_cast<std::size_t>(nf));
#pragma omp parallel for schedule(static)
  for (Eigen::Index f = 0; f < nf; ++f) faces[std::size_t(f)] = face_geometry(mesh, f);

  // Pass 1: second fundamental form per face, accumulated into vertex frames.
  std::vector<Form2> face_form(static_cast<std::size_t>(nf));
#pragma omp parallel for schedule(static)
  for (Eigen::Index f = 0; f < nf; ++f) {
    const FaceGeometry& g = faces[std::size_t(f)];
    Eigen::Matrix3d normal_matrix = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i) {
      const double eu = g.edge[i].dot(g.frame.u), ev = g.edge[i].dot(g.frame.v);
      const V3 dn = normals[std::size_t(mesh.F(f, (i + 2) % 3))] -
                    normals[std::size_t(mesh.F(f, (i + 1) % 3))];
      const double du = dn.dot(g.frame.u), dv = dn.dot(g.frame.v);
      // e*eu + f*ev = du ; f*eu + g*ev = dv
      const Eigen::Vector3d r1(eu, ev, 0), r2(0, eu, ev);
      normal_matrix += r1 * r1.transpose() + r2 * r2.transpose();
      rhs += r1 * du + r2 * dv;
    }
    const Eigen::Vector3d x = normal_matrix.ldlt().solve(rhs);
    face_form[std::size_t(f)] = x.allFinite() ? Form2{x[0], x[1], x[2]} : Form2{};
  }
  std::vector<Form2> vertex_form(nv);
  std::vector<double> weight_sum(nv, 0.0);
  for (Eigen::Index f = 0; f < nf; ++f) {
    const FaceGeometry& g = faces[std::size_t(f)];
    for (int c = 0; c < 3; ++c) {
      const auto i = std::size_t(mesh.F(f, c));
      const Frame carried = carry_frame(g.frame, normals[i]);
      const Form2 local = reexpress(face_form[std::size_t(f)], carried, frames[i].u, frames[i].v);
      const double w = g.corner_area[c];
      vertex_form[i].e += w * local.e;
      vertex_form[i].f += w * local.f;
      vertex_form[i].g += w * local.g;
      weight_sum[i] += w;
    }
  }

  std::vector<VertexCurvature> result(nv);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < nv; ++i) {
    Form2& s = vertex_form[i];
    if (weight_sum[i] > 0) {
      s.e /= weight_sum[i];
      s.f /= weight_sum[i];
      s.g /= weight_sum[i];
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(
        (Eigen::Matrix2d() << s.e, s.f, s.f, s.g).finished());
    // Eigenvalues ascending: index 1 is the larger curvature.
    const Eigen::Vector2d dir = solver.eigenvectors().col(1);
    VertexCurvature& out = result[i];
    out.normal = to_vec(normals[i]);
    const V3 e1 = (dir[0] * frames[i].u + dir[1] * frames[i].v).normalized();
    out.e1 = to_vec(e1);
    out.e2 = to_vec(normals[i].cross(e1));
    out.k1 = solver.eigenvalues()[1];
    out.k2 = solver.eigenvalues()[0];
  }
  // From here on the vertex frame is the principal frame.
  for (std::size_t i = 0; i < nv; ++i)
    frames[i] = {to_eigen(result[i].e1), to_eigen(result[i].e2), normals[i]};

  // Pass 2: derivative tensor per face from differences of vertex tensors.
  std::vector<Form3> face_derivative(static_cast<std::size_t>(nf));
#pragma omp parallel for schedule(static)
  for (Eigen::Index f = 0; f < nf; ++f) {
    const FaceGeometry& g = faces[std::size_t(f)];
    Form2 corner_form[3];
    for (int c = 0; c < 3; ++c) {
      const auto i = std::size_t(mesh.F(f, c));
      const Frame carried = carry_frame(frames[i], g.frame.n);
      const Form2 principal{result[i].k1, 0, result[i].k2};
      corner_form[c] = reexpress(principal, carried, g.frame.u, g.frame.v);
    }
    Eigen::Matrix4d normal_matrix = Eigen::Matrix4d::Zero();
    Eigen::Vector4d rhs = Eigen::Vector4d::Zero();
    for (int i = 0; i < 3; ++i) {
      const double eu = g.edge[i].dot(g.frame.u), ev = g.edge[i].dot(g.frame.v);
      const Form2& from = corner_form[(i + 1) % 3];
      const Form2& to = corner_form[(i + 2) % 3];
      // de = a eu + b ev ; df = b eu + c ev ; dg = c eu + d ev
      const Eigen::Vector4d r1(eu, ev, 0, 0), r2(0, eu, ev, 0), r3(0, 0, eu, ev);
      normal_matrix += r1 * r1.transpose() + r2 * r2.transpose() + r3 * r3.transpose();
      rhs += r1 * (to.e - from.e) + r2 * (to.f - from.f) + r3 * (to.g - from.g);
    }
    const Eigen::Vector4d x = normal_matrix.ldlt().solve(rhs);
    face_derivative[std::size_t(f)] = x.allFinite() ? Form3{x[0], x[1], x[2], x[3]} : Form3{};
  }
  std::vector<Form3> vertex_derivative(nv);
  for (Eigen::Index f = 0; f < nf; ++f) {
    const FaceGeometry& g = faces[std::size_t(f)];
    for (int c = 0; c < 3; ++c) {
      const auto i = std::size_t(mesh.F(f, c));
      const Frame carried = carry_frame(g.frame, normals[i]);
      const Form3 local =
          reexpress(face_derivative[std::size_t(f)], carried, frames[i].u, frames[i].v);
      const double w = g.corner_area[c];
      vertex_derivative[i].a += w * local.a;
      vertex_derivative[i].b += w * local.b;
      vertex_derivative[i].c += w * local.c;
      vertex_derivative[i].d += w * local.d;
    }
  }
  for (std::size_t i = 0; i < nv; ++i) {
    if (weight_sum[i] <= 0) continue;
    result[i].a = vertex_derivative[i].a / weight_sum[i];
    result[i].b = vertex_derivative[i].b / weight_sum[i];
    result[i].c = vertex_derivative[i].c / weight_sum[i];
    result[i].d = vertex_derivative[i].d / weight_sum[i];
  }
  return result;
}

RadialCurvature radial_curvature(const VertexCurvature& vertex, const Vec3& to_eye) {
  RadialCurvature r;
  r.cos_theta = dot(vertex.normal, to_eye);
  const double w1 = dot(to_eye, vertex.e1), w2 = dot(to_eye, vertex.e2);
  r.sin_theta = std::sqrt(w1 * w1 + w2 * w2);
  if (r.sin_theta < 1e-12) {
    // Frontal point: the radial direction is undefined; no contour here.
    r.kappa_r = 0.5 * (vertex.k1 + vertex.k2);
    return r;
  }
  const double c = w1 / r.sin_theta, s = w2 / r.sin_theta;
  r.kappa_r = vertex.k1 * c * c + vertex.k2 * s * s;
  const double cross_term = (vertex.k2 - vertex.k1) * c * s;  // II(w, n x w)
  const double cww = vertex.a * c * c * c + 3 * vertex.b * c * c * s + 3 * vertex.c * c * s * s +
                     vertex.d * s * s * s;
  r.dw_kappa_r = cww - 2.0 * (r.cos_theta / r.sin_theta) * cross_term * cross_term;
  return r;
}

}  // namespace persuade::stimulus
