// The mesh and saliency commands, run as a user would.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "persuade/filter/mesh_io.hpp"
#include "persuade/filter/procedural.hpp"
#include "persuade/filter/saliency.hpp"
#include "test_support.hpp"

namespace persuade::filter {
namespace {

using persuade::testing::run_persuade;
using persuade::testing::TempDir;
using persuade::testing::write_text;

TEST(MeshCommand, GolfballWritesTheRequestedVertexCount) {
  TempDir dir;
  const auto r =
      run_persuade({"mesh", "golfball", "--vertices", "2000", "-o", (dir / "g.ply").string()});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(r.out, "wrote " + (dir / "g.ply").string() + ": 2562 vertices, 5120 faces\n");
  EXPECT_EQ(read_mesh(dir / "g.ply").V, golf_ball({.min_vertices = 2000}).V);
}

TEST(MeshCommand, ReliefAndCreaturesPrintJson) {
  TempDir dir;
  for (const char* kind : {"relief", "creatures"}) {
    const auto path = (dir / (std::string(kind) + ".obj")).string();
    const auto r = run_persuade({"mesh", kind, "--vertices", "3000", "-o", path, "--json"});
    ASSERT_EQ(r.exit_status, 0) << r.err;
    const auto json = nlohmann::json::parse(r.out);
    const Mesh mesh = read_mesh(path);
    EXPECT_EQ(json["vertices"], mesh.vertex_count()) << kind;
    EXPECT_EQ(json["faces"], mesh.face_count()) << kind;
    EXPECT_GE(mesh.vertex_count(), 3000) << kind;
  }
}

TEST(MeshCommand, SubdivideReachesTheTargetAndKeepsTheOldVerticesFirst) {
  TempDir dir;
  ASSERT_EQ(run_persuade({"mesh", "golfball", "--vertices", "12", "-o", (dir / "ico.off").string()})
                .exit_status,
            0);
  const auto r = run_persuade({"mesh", "subdivide", (dir / "ico.off").string(), "--to", "600",
                               "--scheme", "midpoint", "-o", (dir / "fine.ply").string()});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const Mesh coarse = read_mesh(dir / "ico.off");
  const Mesh fine = read_mesh(dir / "fine.ply");
  EXPECT_EQ(fine.vertex_count(), 642);
  EXPECT_EQ(fine.V.topRows(12), coarse.V);
}

TEST(MeshCommand, BadInputIsOneLineExitTwoAndNoOutput) {
  TempDir dir;
  write_text(dir / "bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n");
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::string bad = (dir / "bad.obj").string();
  const std::string out = (dir / "out.ply").string();
  const std::vector<Case> cases = {
      {{"mesh", "subdivide", bad, "--to", "100", "-o", out},
       "persuade: " + bad +
           ":4: vertex index 7 out of range (the file has 3 vertices)\n"},
      {{"mesh", "subdivide", (dir / "missing.off").string(), "--to", "100", "-o", out},
       "persuade: " + (dir / "missing.off").string() +
           ": cannot open (No such file or directory)\n"},
      {{"mesh", "golfball", "-o", (dir / "g.vrml").string()},
       "persuade: " + (dir / "g.vrml").string() +
           ": unknown mesh format '.vrml' (expected .ply, .obj, .off or .stl)\n"},
      {{"saliency", bad, "-o", out},
       "persuade: " + bad +
           ":4: vertex index 7 out of range (the file has 3 vertices)\n"},
      {{"saliency", bad, "-o", (dir / "s.obj").string()},
       "persuade: " + (dir / "s.obj").string() +
           ": saliency output must be a .ply file (it stores a 'saliency' vertex property)\n"},
  };
  for (const Case& c : cases) {
    const auto r = run_persuade(c.args);
    EXPECT_EQ(r.exit_status, 2) << c.args[0];
    EXPECT_EQ(r.err, c.message);
    EXPECT_EQ(dir.files(), std::vector<std::string>{"bad.obj"});
  }
}

TEST(SaliencyCommand, WritesTheSaliencyPropertyAndJsonSummary) {
  TempDir dir;
  ASSERT_EQ(
      run_persuade({"mesh", "creatures", "--vertices", "3000", "-o", (dir / "c.ply").string()})
          .exit_status,
      0);
  const auto r = run_persuade(
      {"saliency", (dir / "c.ply").string(), "-o", (dir / "s.ply").string(), "--json"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto json = nlohmann::json::parse(r.out);  // exactly one object on stdout
  const Mesh out = read_mesh(dir / "s.ply");
  const Eigen::VectorXd expected = mesh_saliency(read_mesh(dir / "c.ply")).saliency;
  const Eigen::VectorXd& written = out.vertex_attributes.at("saliency");
  EXPECT_EQ(written, expected);
  EXPECT_EQ(json["vertices"], out.vertex_count());
  EXPECT_DOUBLE_EQ(json["max"].get<double>(), expected.maxCoeff());
  EXPECT_DOUBLE_EQ(json["min"].get<double>(), expected.minCoeff());
  EXPECT_DOUBLE_EQ(json["mean"].get<double>(), expected.mean());
  EXPECT_GT(json["seconds"].get<double>(), 0.0);
}

}  // namespace
}  // namespace persuade::filter
