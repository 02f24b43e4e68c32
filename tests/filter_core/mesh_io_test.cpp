#include <cmath>
#include <cstring>
#include <fstream>

#include <gtest/gtest.h>

#include "mesh_test_support.hpp"
#include "persuade/core/error.hpp"
#include "persuade/filter/mesh_check.hpp"
#include "persuade/filter/mesh_io.hpp"
#include "persuade/filter/procedural.hpp"
#include "test_support.hpp"

#ifdef PERSUADE_HAVE_OPENMESH
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#endif

namespace persuade::filter {
namespace {

using persuade::testing::TempDir;
using persuade::testing::write_text;

Mesh attributed_sphere() {
  Mesh mesh = icosphere(2, 1.5);
  Eigen::VectorXd saliency(mesh.vertex_count());
  for (Eigen::Index v = 0; v < mesh.vertex_count(); ++v)
    saliency[v] = 0.1 * static_cast<double>(v) + 1.0 / 3.0;
  mesh.vertex_attributes["saliency"] = saliency;
  mesh.vertex_attributes["delta_c"] = -saliency;
  return mesh;
}

std::string error_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(MeshIo, PlyBinaryAndAsciiRoundTripPositionsFacesAndAttributesExactly) {
  const Mesh mesh = attributed_sphere();
  TempDir dir;
  for (const bool binary : {true, false}) {
    const auto path = dir / (binary ? "binary.ply" : "ascii.ply");
    write_mesh(path, mesh, MeshWriteOptions{.ply_binary = binary});
    const Mesh back = read_mesh(path);
    EXPECT_EQ(back.V, mesh.V) << path;
    EXPECT_EQ(back.F, mesh.F) << path;
    ASSERT_EQ(back.vertex_attributes.size(), 2u);
    EXPECT_EQ(back.vertex_attributes.at("saliency"), mesh.vertex_attributes.at("saliency"));
    EXPECT_EQ(back.vertex_attributes.at("delta_c"), mesh.vertex_attributes.at("delta_c"));
  }
}

TEST(MeshIo, PlySinglePrecisionWritesFloatProperties) {
  const Mesh mesh = attributed_sphere();
  TempDir dir;
  write_mesh(dir / "f.ply", mesh,
             MeshWriteOptions{.ply_binary = true, .ply_single_precision = true});
  const std::string bytes = persuade::testing::read_text(dir / "f.ply");
  EXPECT_NE(bytes.find("property float saliency\n"), std::string::npos);
  const Mesh back = read_mesh(dir / "f.ply");
  EXPECT_LT((back.V - mesh.V).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(back.vertex_attributes.at("saliency")[7],
              static_cast<float>(mesh.vertex_attributes.at("saliency")[7]), 0.0);
}

TEST(MeshIo, ObjAndOffRoundTripExactlyAndKeepVertexOrder) {
  const Mesh mesh = icosphere(2);
  TempDir dir;
  for (const char* name : {"m.obj", "m.off"}) {
    write_mesh(dir / name, mesh);
    const Mesh back = read_mesh(dir / name);
    EXPECT_EQ(back.V, mesh.V) << name;
    EXPECT_EQ(back.F, mesh.F) << name;
  }
}

TEST(MeshIo, StlRoundTripMergesCornersBackIntoTheSameVertices) {
  const Mesh mesh = icosphere(1);
  TempDir dir;
  write_mesh(dir / "m.stl", mesh);
  MeshReadReport report;
  const Mesh back = read_mesh(dir / "m.stl", &report);
  EXPECT_EQ(back.vertex_count(), mesh.vertex_count());
  EXPECT_EQ(back.face_count(), mesh.face_count());
  EXPECT_EQ(report.stl_corners_merged, 3 * mesh.face_count() - mesh.vertex_count());
  // STL stores floats; positions agree to float precision after merging.
  const Eigen::Index some_face = 17;
  for (int k = 0; k < 3; ++k)
    EXPECT_LT((back.V.row(back.F(some_face, k)) - mesh.V.row(mesh.F(some_face, k))).norm(), 1e-6);
}

// STL joins corners at the same point: a face whose corners differ only
// below float precision would come back with a repeated corner and be
// dropped, so the writer refuses it, names the face and writes nothing.
// (Found by the STL fuzzer: an ASCII STL with z = 1.3368089053625086e19 and
// 1.3368089053168603e19, one float apart of 1.1e12.)
TEST(MeshIo, StlWriterRefusesAFaceWhoseCornersMeetInFloat) {
  Mesh mesh;
  mesh.V.resize(3, 3);
  mesh.V << 1, 0, 1.3368089053625086e19, 1, 0, 1.3368089053168603e19, 0, 1, 0;
  mesh.F.resize(1, 3);
  mesh.F << 0, 1, 2;
  TempDir dir;
  try {
    write_mesh(dir / "m.stl", mesh);
    FAIL() << "the STL writer accepted a face it cannot keep";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("m.stl"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("face 0 has two corners at the same point"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "m.stl"));
  // PLY keeps shared vertices, so the face survives there.
  write_mesh(dir / "m.ply", mesh);
  EXPECT_EQ(read_mesh(dir / "m.ply").face_count(), 1);
}

TEST(MeshIo, AsciiStlIsRead) {
  TempDir dir;
  write_text(
      dir / "t.stl",
      "solid t\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n"
      "   vertex 0 1 0\n  endloop\n endfacet\n facet normal 0 0 1\n  outer loop\n"
      "   vertex 1 0 0\n   vertex 1 1 0\n   vertex 0 1 0\n  endloop\n endfacet\nendsolid t\n");
  const Mesh mesh = read_mesh(dir / "t.stl");
  EXPECT_EQ(mesh.vertex_count(), 4);
  ASSERT_EQ(mesh.face_count(), 2);
  EXPECT_EQ(mesh.F.row(1), Eigen::RowVector3i(1, 3, 2));
}

TEST(MeshIo, ObjPolygonsBecomeFansAndSlashFormsAndNegativeIndicesWork) {
  TempDir dir;
  write_text(dir / "q.obj",
             "# quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
             "f 1/1/1 2//1 3/1 4\nf -4 -2 -1\n");
  MeshReadReport report;
  const Mesh mesh = read_mesh(dir / "q.obj", &report);
  ASSERT_EQ(mesh.face_count(), 3);
  EXPECT_EQ(mesh.F.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_EQ(mesh.F.row(1), Eigen::RowVector3i(0, 2, 3));
  EXPECT_EQ(mesh.F.row(2), Eigen::RowVector3i(0, 2, 3));
  EXPECT_EQ(report.polygons_triangulated, 1);
}

// A strip 0 1 2 3 4 -1 5 6 7 with alternating winding: triangles (0,1,2),
// (2,1,3), (2,3,4), then a restart with (5,6,7).
const char* const kStripHeader =
    "ply\nformat %s 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
    "element tristrips 1\nproperty list int int vertex_indices\nend_header\n";

void expect_strip_faces(const Mesh& mesh) {
  ASSERT_EQ(mesh.vertex_count(), 8);
  ASSERT_EQ(mesh.face_count(), 4);
  EXPECT_EQ(mesh.F.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_EQ(mesh.F.row(1), Eigen::RowVector3i(2, 1, 3));
  EXPECT_EQ(mesh.F.row(2), Eigen::RowVector3i(2, 3, 4));
  EXPECT_EQ(mesh.F.row(3), Eigen::RowVector3i(5, 6, 7));
}

TEST(MeshIo, AsciiPlyTriangleStripsRestartAndAlternateWinding) {
  TempDir dir;
  char header[512];
  std::snprintf(header, sizeof header, kStripHeader, "ascii");
  std::string text = header;
  for (int v = 0; v < 8; ++v) text += std::to_string(v % 2) + " " + std::to_string(v / 2) + " 0\n";
  text += "9 0 1 2 3 4 -1 5 6 7\n";
  write_text(dir / "s.ply", text);
  expect_strip_faces(read_mesh(dir / "s.ply"));
}

TEST(MeshIo, BinaryPlyTriangleStripsDropSwapTriangles) {
  TempDir dir;
  char header[512];
  std::snprintf(header, sizeof header, kStripHeader, "binary_little_endian");
  std::string bytes = header;
  const auto put = [&](auto value) {
    bytes.append(reinterpret_cast<const char*>(&value), sizeof value);
  };
  for (int v = 0; v < 8; ++v) {
    put(static_cast<float>(v % 2));
    put(static_cast<float>(v / 2));
    put(0.0f);
  }
  // The trailing 4 4 makes triangle (3, 4, 4), which repeats an index.
  const std::int32_t strip[] = {0, 1, 2, 3, 4, 4, -1, 5, 6, 7};
  put(std::int32_t{10});
  for (const std::int32_t i : strip) put(i);
  write_text(dir / "s.ply", bytes);
  MeshReadReport report;
  expect_strip_faces(read_mesh(dir / "s.ply", &report));
  EXPECT_EQ(report.repeated_index_faces_dropped, 1);
}

TEST(MeshIo, PlyExtraElementsAndListPropertiesAreSkipped) {
  TempDir dir;
  write_text(
      dir / "e.ply",
      "ply\nformat ascii 1.0\ncomment x\nelement vertex 3\nproperty double x\nproperty double y\n"
      "property double z\nproperty uchar red\nelement face 1\nproperty uchar flags\n"
      "property list uchar int vertex_indices\nproperty list uchar float texcoord\n"
      "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n"
      "0 0 0 255\n1 0 0 0\n0 1 0 7\n9 3 0 1 2 2 0.5 0.5\n0 1\n");
  const Mesh mesh = read_mesh(dir / "e.ply");
  ASSERT_EQ(mesh.face_count(), 1);
  EXPECT_EQ(mesh.F.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_EQ(mesh.vertex_attributes.at("red")[2], 7.0);
}

TEST(MeshIo, BigEndianPlyIsRead) {
  TempDir dir;
  std::string bytes =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const auto put_be = [&](auto value) {
    char raw[sizeof value];
    std::memcpy(raw, &value, sizeof value);
    for (std::size_t i = sizeof value; i-- > 0;) bytes.push_back(raw[i]);
  };
  for (const float c : {0.f, 0.f, 0.f, 2.f, 0.f, 0.f, 0.f, 3.f, 0.f}) put_be(c);
  bytes.push_back(3);
  for (const std::int32_t i : {0, 1, 2}) put_be(i);
  write_text(dir / "b.ply", bytes);
  const Mesh mesh = read_mesh(dir / "b.ply");
  EXPECT_EQ(mesh.V(1, 0), 2.0);
  EXPECT_EQ(mesh.V(2, 1), 3.0);
}

// ---- errors: one line, naming the file (and line) -----------------------

TEST(MeshIoErrors, UnknownExtensionNamesTheFormats) {
  EXPECT_EQ(error_of([] { read_mesh("model.xyz"); }),
            "model.xyz: unknown mesh format '.xyz' (expected .ply, .obj, .off or .stl)");
}

TEST(MeshIoErrors, MissingFileIsInputError) {
  const std::string message = error_of([] { read_mesh("/nonexistent/m.obj"); });
  EXPECT_EQ(message.rfind("/nonexistent/m.obj: cannot open", 0), 0u) << message;
}

TEST(MeshIoErrors, ObjOutOfRangeIndexNamesTheLine) {
  TempDir dir;
  const auto path = dir / "bad.obj";
  write_text(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n");
  EXPECT_EQ(error_of([&] { read_mesh(path); }),
            path.string() + ":5: vertex index 9 out of range (the file has 3 vertices)");
}

TEST(MeshIoErrors, ObjMalformedCoordinateNamesTheLine) {
  TempDir dir;
  const auto path = dir / "bad.obj";
  write_text(path, "v 0 0 0\nv 1 zero 0\n");
  EXPECT_EQ(error_of([&] { read_mesh(path); }),
            path.string() + ":2: malformed vertex coordinate 'zero'");
}

TEST(MeshIoErrors, NonFiniteCoordinateIsAnError) {
  TempDir dir;
  const auto path = dir / "nan.off";
  write_text(path, "OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(error_of([&] { read_mesh(path); }),
            path.string() + ":4: vertex 1 has a non-finite coordinate");
}

TEST(MeshIoErrors, EmptyFileAndMeshWithoutFacesAreErrors) {
  TempDir dir;
  write_text(dir / "empty.ply", "");
  EXPECT_EQ(error_of([&] { read_mesh(dir / "empty.ply"); }),
            (dir / "empty.ply").string() + ": the file is empty");
  write_text(dir / "points.obj", "v 0 0 0\nv 1 0 0\n");
  EXPECT_EQ(error_of([&] { read_mesh(dir / "points.obj"); }),
            (dir / "points.obj").string() + ": the mesh has no faces");
}

TEST(MeshIoErrors, TruncatedOffAndBinaryPlyAreErrors) {
  TempDir dir;
  write_text(dir / "t.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n");
  EXPECT_EQ(error_of([&] { read_mesh(dir / "t.off"); }),
            (dir / "t.off").string() + ":4: the file ends after 2 of 4 vertices");
  const Mesh mesh = icosphere(1);
  write_mesh(dir / "whole.ply", mesh);
  const std::string bytes = persuade::testing::read_text(dir / "whole.ply");
  write_text(dir / "cut.ply", bytes.substr(0, bytes.size() - 7));
  EXPECT_EQ(error_of([&] { read_mesh(dir / "cut.ply"); }),
            (dir / "cut.ply").string() + ": the PLY data ends early");
}

TEST(MeshIoErrors, NotAPlyFile) {
  TempDir dir;
  write_text(dir / "x.ply", "hello\n");
  EXPECT_EQ(error_of([&] { read_mesh(dir / "x.ply"); }),
            (dir / "x.ply").string() + ":1: not a PLY file (it does not start with 'ply')");
}

TEST(MeshIoErrors, WritingToAMissingFolderLeavesNothing) {
  EXPECT_THROW(write_mesh("/nonexistent-dir/out.ply", icosphere(0)), RunError);
  EXPECT_EQ(error_of([] { write_mesh("out.xyz", icosphere(0)); }),
            "out.xyz: unknown mesh format '.xyz' (expected .ply, .obj, .off or .stl)");
}

TEST(MeshIoErrors, AttributeOfWrongLengthIsRejected) {
  Mesh mesh = icosphere(0);
  mesh.vertex_attributes["saliency"] = Eigen::VectorXd::Zero(3);
  TempDir dir;
  EXPECT_EQ(
      error_of([&] { write_mesh(dir / "a.ply", mesh); }),
      (dir / "a.ply").string() + ": vertex attribute 'saliency' has 3 values for 12 vertices");
  EXPECT_TRUE(dir.files().empty());
}

// ---- validation policy ------------------------------------------------------

TEST(MeshCheck, CountsZeroAreaFacesIsolatedVerticesAndNonManifoldEdges) {
  Mesh mesh;
  mesh.V.resize(6, 3);
  mesh.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 2, 0, 0, 9, 9, 9;
  // Three triangles share edge 0-1 (non-manifold); (0,1,4) is collinear.
  mesh.F.resize(3, 3);
  mesh.F << 0, 1, 2, 1, 0, 3, 0, 1, 4;
  validate_mesh(mesh, "m");
  const MeshDiagnostics d = diagnose_mesh(mesh);
  EXPECT_EQ(d.zero_area_faces, 1);
  EXPECT_EQ(d.isolated_vertices, 1);
  EXPECT_EQ(d.non_manifold_edges, 1);
  EXPECT_EQ(d.boundary_edges, 6);
}

TEST(MeshCheck, ValidateRejectsRepeatedAndOutOfRangeIndices) {
  Mesh mesh = icosphere(0);
  mesh.F(3, 2) = mesh.F(3, 0);
  EXPECT_EQ(error_of([&] { validate_mesh(mesh, "m"); }), "m: face 3 repeats a vertex index");
  mesh.F(3, 2) = 12;
  EXPECT_EQ(error_of([&] { validate_mesh(mesh, "m"); }),
            "m: face 3 has vertex index 12 out of range (the mesh has 12 vertices)");
}

TEST(MeshCheck, ProceduralSphereIsClosedAndManifold) {
  const MeshDiagnostics d = diagnose_mesh(icosphere(3));
  EXPECT_EQ(d.vertices, 642);
  EXPECT_EQ(d.zero_area_faces + d.isolated_vertices + d.boundary_edges + d.non_manifold_edges, 0);
}

TEST(MeshCheck, OrientationAndVolumeTellClosedOutwardMeshesApart) {
  Mesh sphere = icosphere(3);
  const MeshDiagnostics outward = diagnose_mesh(sphere);
  EXPECT_EQ(outward.inconsistent_edges, 0);
  // An icosphere is inscribed in the unit sphere: a little under 4/3 pi.
  EXPECT_GT(outward.signed_volume, 0.95 * 4.0 / 3.0 * M_PI);
  EXPECT_LT(outward.signed_volume, 4.0 / 3.0 * M_PI);
  EXPECT_TRUE(outward.closed_and_outward());

  Mesh one_flipped = sphere;
  std::swap(one_flipped.F(0, 1), one_flipped.F(0, 2));
  const MeshDiagnostics flipped = diagnose_mesh(one_flipped);
  EXPECT_EQ(flipped.inconsistent_edges, 3);
  EXPECT_FALSE(flipped.closed_and_outward());

  Mesh inward = sphere;
  inward.F.col(1).swap(inward.F.col(2));
  const MeshDiagnostics in = diagnose_mesh(inward);
  EXPECT_EQ(in.inconsistent_edges, 0);
  EXPECT_NEAR(in.signed_volume, -outward.signed_volume, 1e-12);
  EXPECT_FALSE(in.closed_and_outward());

  Mesh open = sphere;
  open.F.conservativeResize(open.F.rows() - 1, 3);
  EXPECT_EQ(diagnose_mesh(open).boundary_edges, 3);
  EXPECT_FALSE(diagnose_mesh(open).closed_and_outward());
}

// ---- the shared meshes -------------------------------------------------------

TEST(SharedMeshes, IgeaTriangleStripsBecomeAClosedSurfaceOfFaces) {
  PERSUADE_REQUIRE_SHARED_DATA();
  MeshReadReport report;
  const Mesh mesh = read_mesh(testing::shared_mesh("igea.ply"), &report);
  EXPECT_EQ(mesh.vertex_count(), 134345);
  // A strip mesh has about twice as many triangles as vertices.
  EXPECT_GT(mesh.face_count(), 260000);
  EXPECT_LT(mesh.face_count(), 2 * 134345 + 10);
  const MeshDiagnostics d = diagnose_mesh(mesh);
  EXPECT_EQ(d.isolated_vertices, 0);
  EXPECT_EQ(d.non_manifold_edges, 0);
}

TEST(SharedMeshes, EveryMeshReadsWithFacesAndSurvivesAPlyRoundTrip) {
  PERSUADE_REQUIRE_SHARED_DATA();
  TempDir dir;
  for (const auto& path : testing::shared_meshes()) {
    const Mesh mesh = read_mesh(path);
    EXPECT_GT(mesh.face_count(), 0) << path;
    write_mesh(dir / "copy.ply", mesh);
    const Mesh back = read_mesh(dir / "copy.ply");
    EXPECT_EQ(back.V, mesh.V) << path;
    EXPECT_EQ(back.F, mesh.F) << path;
  }
}

TEST(SharedMeshes, ArmadilloHasTheHeaderCounts) {
  PERSUADE_REQUIRE_SHARED_DATA();
  const Mesh mesh = read_mesh(testing::shared_mesh("armadillo.off"));
  EXPECT_EQ(mesh.vertex_count(), 26002);
  EXPECT_EQ(mesh.face_count(), 52000);
  EXPECT_DOUBLE_EQ(mesh.V(0, 0), -52.9283);
}

#ifdef PERSUADE_HAVE_OPENMESH
// OpenMesh is an independent reader: where it works (OFF, OBJ of manifold
// triangle meshes) it must see the same vertices and faces in the same order.
TEST(SharedMeshes, AgreesWithOpenMeshOnOffAndObj) {
  PERSUADE_REQUIRE_SHARED_DATA();
  for (const char* name : {"armadillo.off", "stanford-bunny.obj", "fandisk.obj"}) {
    const Mesh mesh = read_mesh(testing::shared_mesh(name));
    OpenMesh::TriMesh_ArrayKernelT<> reference;
    omerr().disable();
    ASSERT_TRUE(OpenMesh::IO::read_mesh(reference, testing::shared_mesh(name).string())) << name;
    ASSERT_EQ(static_cast<Eigen::Index>(reference.n_vertices()), mesh.vertex_count()) << name;
    ASSERT_EQ(static_cast<Eigen::Index>(reference.n_faces()), mesh.face_count()) << name;
    double worst = 0;
    for (const auto vh : reference.vertices()) {
      const auto p = reference.point(vh);
      for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(p[k] - mesh.V(vh.idx(), k)));
    }
    EXPECT_LT(worst, 1e-4) << name << " (OpenMesh stores float positions)";
    int mismatched = 0;
    for (const auto fh : reference.faces()) {
      std::vector<int> corners;
      for (const auto vh : reference.fv_range(fh)) corners.push_back(vh.idx());
      // OpenMesh may start the cycle at another corner; compare as cycles.
      const Eigen::RowVector3i ours = mesh.F.row(fh.idx());
      bool same = false;
      for (int r = 0; r < 3; ++r)
        same = same || (corners[0] == ours[r] && corners[1] == ours[(r + 1) % 3] &&
                        corners[2] == ours[(r + 2) % 3]);
      mismatched += same ? 0 : 1;
    }
    EXPECT_EQ(mismatched, 0) << name;
  }
}

TEST(SharedMeshes, OpenMeshReadsIgeaAsZeroFacesWhichIsWhyWeDoNot) {
  PERSUADE_REQUIRE_SHARED_DATA();
  OpenMesh::TriMesh_ArrayKernelT<> reference;
  omerr().disable();
  const bool ok = OpenMesh::IO::read_mesh(reference, testing::shared_mesh("igea.ply").string());
  // Documents the trap our reader exists for; if OpenMesh is fixed this
  // test tells us so.
  EXPECT_TRUE(!ok || reference.n_faces() == 0);
}
#endif

}  // namespace
}  // namespace persuade::filter
