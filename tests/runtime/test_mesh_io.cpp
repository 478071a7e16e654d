// Mesh reading (OBJ, OFF, PLY ascii/binary, STL ascii/binary) through
// OpenMesh, the defect analysis, the writers and the error cases. Small
// files are written here byte by byte so the expected contents are known
// independently of the reader.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "runtime/errors.h"
#include "runtime/mesh_io.h"
#include "runtime/triangle_mesh.h"
#include "support/test_support.h"

namespace strata {
namespace {

namespace fs = std::filesystem;

// A regular-ish tetrahedron with outward (counter-clockwise) faces; volume 1/6.
const char* kTetraObj =
    "# tetrahedron\n"
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
    "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

// Unit cube as six quads (fan-triangulated to 12 triangles).
const char* kCubeObj =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
    "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

template <typename T>
void put(std::string& s, T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    s.append(b, sizeof(T));
}

struct Tri {
    float v[3][3];
};

// The cube's 12 triangles as a triangle list (for STL).
std::vector<Tri> cube_triangles() {
    const float P[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    const int Q[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
    std::vector<Tri> out;
    for (auto& q : Q)
        for (int k = 1; k < 3; ++k) {
            Tri t;
            int idx[3] = {q[0], q[k], q[k + 1]};
            for (int c = 0; c < 3; ++c)
                for (int d = 0; d < 3; ++d) t.v[c][d] = P[idx[c]][d];
            out.push_back(t);
        }
    return out;
}

std::string binary_stl(const std::vector<Tri>& tris) {
    std::string s(80, ' ');
    put<std::uint32_t>(s, static_cast<std::uint32_t>(tris.size()));
    for (const auto& t : tris) {
        for (int d = 0; d < 3; ++d) put<float>(s, 0.f);  // normal (readers recompute)
        for (int c = 0; c < 3; ++c)
            for (int d = 0; d < 3; ++d) put<float>(s, t.v[c][d]);
        put<std::uint16_t>(s, 0);
    }
    return s;
}

std::string ascii_stl(const std::vector<Tri>& tris) {
    std::string s = "solid cube\n";
    for (const auto& t : tris) {
        s += " facet normal 0 0 0\n  outer loop\n";
        for (int c = 0; c < 3; ++c)
            s += "   vertex " + std::to_string(t.v[c][0]) + " " + std::to_string(t.v[c][1]) + " " +
                 std::to_string(t.v[c][2]) + "\n";
        s += "  endloop\n endfacet\n";
    }
    return s + "endsolid cube\n";
}

// Binary little-endian PLY of the tetrahedron with uchar colours and float quality.
std::string binary_ply_tetra() {
    std::string s =
        "ply\nformat binary_little_endian 1.0\nelement vertex 4\n"
        "property float x\nproperty float y\nproperty float z\n"
        "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty float quality\n"
        "element face 4\nproperty list uchar int vertex_indices\nend_header\n";
    const float P[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int v = 0; v < 4; ++v) {
        for (float c : P[v]) put<float>(s, c);
        put<std::uint8_t>(s, static_cast<std::uint8_t>(v * 80));
        put<std::uint8_t>(s, 255);
        put<std::uint8_t>(s, 0);
        put<float>(s, 0.25f * v);
    }
    const int F[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    for (auto& f : F) {
        put<std::uint8_t>(s, 3);
        for (int v : f) put<std::int32_t>(s, v);
    }
    return s;
}

fs::path write(const fs::path& dir, const std::string& name, const std::string& bytes) {
    fs::path p = dir / name;
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
}

void expect_tetrahedron(const TriangleMesh& m) {
    ASSERT_EQ(m.num_vertices(), 4u);
    ASSERT_EQ(m.num_triangles(), 4u);
    EXPECT_NEAR(m.signed_volume(), 1.0 / 6.0, 1e-6);
    MeshDefects d = analyze_defects(m);
    EXPECT_TRUE(d.closed_manifold()) << d.describe();
    EXPECT_EQ(d.edges, 6u);
}

void expect_unit_cube(const TriangleMesh& m) {
    ASSERT_EQ(m.num_triangles(), 12u);
    EXPECT_EQ(m.num_vertices(), 8u);  // STL readers must weld the corners
    EXPECT_NEAR(m.signed_volume(), 1.0, 1e-6);
    MeshDefects d = analyze_defects(m);
    EXPECT_TRUE(d.closed_manifold()) << d.describe();
    Box b = m.bounds();
    EXPECT_EQ(b.lo, (Vec3{0, 0, 0}));
    EXPECT_EQ(b.hi, (Vec3{1, 1, 1}));
}

template <typename F>
RuntimeError expect_error(F&& f) {
    try {
        f();
    } catch (const RuntimeError& e) {
        return e;
    }
    ADD_FAILURE() << "no RuntimeError thrown";
    return RuntimeError(ErrorKind::Internal, "");
}

TEST(MeshIo, ReadsObjTetrahedronAndQuadCube) {
    auto dir = test::temp_dir("mesh_io_obj");
    expect_tetrahedron(read_mesh(write(dir, "tetra.obj", kTetraObj).string()));
    expect_unit_cube(read_mesh(write(dir, "cube.obj", kCubeObj).string()));
}

TEST(MeshIo, ReadsObjVertexColours) {
    auto dir = test::temp_dir("mesh_io_objc");
    std::string obj =
        "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nv 0 0 1 0.5 0.5 0.5\n"
        "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    TriangleMesh m = read_mesh(write(dir, "coloured.obj", obj).string());
    expect_tetrahedron(m);
    ASSERT_TRUE(m.has_colors());
    EXPECT_NEAR(m.colors[0].x, 1.0, 1e-6);
    EXPECT_NEAR(m.colors[1].y, 1.0, 1e-6);
    EXPECT_NEAR(m.colors[3].z, 0.5, 1e-6);
    EXPECT_FALSE(read_mesh(write(dir, "plain.obj", kTetraObj).string()).has_colors());
}

TEST(MeshIo, ReadsOff) {
    auto dir = test::temp_dir("mesh_io_off");
    std::string off = "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
    expect_tetrahedron(read_mesh(write(dir, "tetra.off", off).string()));
}

TEST(MeshIo, ReadsAsciiPlyWithColoursAndQuality) {
    auto dir = test::temp_dir("mesh_io_ply");
    std::string ply =
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
        "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty float quality\n"
        "element face 4\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0 255 0 0 0.5\n1 0 0 0 255 0 1.5\n0 1 0 0 0 255 2.5\n0 0 1 51 102 153 3.5\n"
        "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
    TriangleMesh m = read_mesh(write(dir, "tetra.ply", ply).string());
    expect_tetrahedron(m);
    ASSERT_TRUE(m.has_colors());
    EXPECT_NEAR(m.colors[0].x, 1.0, 1e-9);
    EXPECT_NEAR(m.colors[1].y, 1.0, 1e-9);
    EXPECT_NEAR(m.colors[2].z, 1.0, 1e-9);
    EXPECT_NEAR(m.colors[3].x, 0.2, 1e-9);
    EXPECT_NEAR(m.colors[3].z, 0.6, 1e-9);
    ASSERT_TRUE(m.has_quality());
    for (int v = 0; v < 4; ++v) EXPECT_NEAR(m.quality[v], v + 0.5, 1e-6);
}

TEST(MeshIo, ReadsBinaryPlyWithColoursAndQuality) {
    auto dir = test::temp_dir("mesh_io_bply");
    TriangleMesh m = read_mesh(write(dir, "tetra_bin.ply", binary_ply_tetra()).string());
    expect_tetrahedron(m);
    ASSERT_TRUE(m.has_colors());
    for (int v = 0; v < 4; ++v) {
        EXPECT_NEAR(m.colors[v].x, v * 80 / 255.0, 1e-9);
        EXPECT_NEAR(m.colors[v].y, 1.0, 1e-9);
    }
    ASSERT_TRUE(m.has_quality());
    for (int v = 0; v < 4; ++v) EXPECT_NEAR(m.quality[v], 0.25 * v, 1e-7);
}

TEST(MeshIo, ReadsAsciiAndBinaryStl) {
    auto dir = test::temp_dir("mesh_io_stl");
    expect_unit_cube(read_mesh(write(dir, "cube_ascii.stl", ascii_stl(cube_triangles())).string()));
    expect_unit_cube(read_mesh(write(dir, "cube_binary.stl", binary_stl(cube_triangles())).string()));
}

TEST(MeshIo, WritersRoundTripWithColours) {
    auto dir = test::temp_dir("mesh_io_write");
    TriangleMesh m = read_mesh(write(dir, "tetra.obj", kTetraObj).string());
    m.colors = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.2, 0.4, 0.6}};
    m.quality = {1, 2, 3, 4};
    for (bool ascii : {true, false}) {
        std::string path = (dir / (ascii ? "out_ascii.ply" : "out_bin.ply")).string();
        write_ply(path, m, ascii);
        TriangleMesh r = read_mesh(path);
        expect_tetrahedron(r);
        ASSERT_TRUE(r.has_colors());
        for (int v = 0; v < 4; ++v) {
            EXPECT_NEAR(r.colors[v].x, m.colors[v].x, 0.5 / 255 + 1e-9);
            EXPECT_NEAR(r.colors[v].z, m.colors[v].z, 0.5 / 255 + 1e-9);
        }
        ASSERT_TRUE(r.has_quality());
        EXPECT_NEAR(r.quality[3], 4.0, 1e-6);
    }
    std::string obj = (dir / "out.obj").string();
    write_obj(obj, m);
    TriangleMesh r = read_mesh(obj);
    expect_tetrahedron(r);
    for (int v = 0; v < 4; ++v) EXPECT_EQ(r.vertices[v], m.vertices[v]);
    // Atomic: nothing but the three outputs and the two inputs is left in the folder.
    int files = 0;
    for (auto& e : fs::directory_iterator(dir)) {
        (void)e;
        ++files;
    }
    EXPECT_EQ(files, 4);
}

TEST(MeshIo, WriteIntoMissingFolderIsCannotCreate) {
    TriangleMesh m;
    m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    m.triangles = {{0, 1, 2}};
    auto e = expect_error([&] { write_obj("/nonexistent_strata_dir/x.obj", m); });
    EXPECT_EQ(e.kind(), ErrorKind::CannotCreate);
    EXPECT_NE(std::string(e.what()).find("/nonexistent_strata_dir"), std::string::npos) << e.what();
}

TEST(MeshIo, MissingFileIsMissingInputNamingThePath) {
    auto e = expect_error([] { read_mesh("/no/such/dir/candy.obj"); });
    EXPECT_EQ(e.kind(), ErrorKind::MissingInput);
    EXPECT_EQ(std::string(e.what()), "/no/such/dir/candy.obj: no such file");
}

TEST(MeshIo, UnsupportedExtensionIsBadInput) {
    auto dir = test::temp_dir("mesh_io_ext");
    auto p = write(dir, "model.xyz", "1 2 3\n");
    auto e = expect_error([&] { read_mesh(p.string()); });
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_EQ(std::string(e.what()), p.string() + ": unsupported mesh format '.xyz' (expected .obj, .off, .ply or .stl)");
}

TEST(MeshIo, EmptyMeshIsBadInput) {
    auto dir = test::temp_dir("mesh_io_empty");
    auto p = write(dir, "points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    auto e = expect_error([&] { read_mesh(p.string()); });
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_EQ(std::string(e.what()), p.string() + ": the mesh has no triangles (empty mesh)");
    auto q = write(dir, "zero.obj", "");
    EXPECT_EQ(expect_error([&] { read_mesh(q.string()); }).kind(), ErrorKind::BadInput);
}

TEST(MeshIo, NonFiniteCoordinatesNameTheVertex) {
    auto dir = test::temp_dir("mesh_io_nan");
    auto tris = cube_triangles();
    tris[5].v[1][2] = std::numeric_limits<float>::quiet_NaN();
    auto p = write(dir, "nan.stl", binary_stl(tris));
    auto e = expect_error([&] { read_mesh(p.string()); });
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("non-finite coordinate"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("vertex "), std::string::npos) << e.what();

    // Binary PLY: the infinity sits in vertex 2, so the message must say so.
    std::string ply = binary_ply_tetra();
    std::size_t header = ply.find("end_header\n") + 11;
    float inf = std::numeric_limits<float>::infinity();
    std::memcpy(&ply[header + 2 * 19 + 4], &inf, 4);  // vertex record: 3 floats + 3 uchar + 1 float = 19 bytes
    auto q = write(dir, "inf.ply", ply);
    auto e2 = expect_error([&] { read_mesh(q.string()); });
    EXPECT_EQ(e2.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e2.what()).find("vertex 2 has a non-finite coordinate"), std::string::npos) << e2.what();

    auto r = write(dir, "nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
    EXPECT_EQ(expect_error([&] { read_mesh(r.string()); }).kind(), ErrorKind::BadInput);
}

TEST(MeshIo, GarbageAndBadIndicesAreBadInput) {
    auto dir = test::temp_dir("mesh_io_bad");
    auto p = write(dir, "garbage.ply", "this is not a ply file\n\x01\x02\x03");
    auto e = expect_error([&] { read_mesh(p.string()); });
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    auto q = write(dir, "badindex.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
    auto e2 = expect_error([&] { read_mesh(q.string()); });
    EXPECT_EQ(e2.kind(), ErrorKind::BadInput) << e2.what();
}

TEST(MeshDefects, CountsHolesNonManifoldEdgesAndFlips) {
    TriangleMesh m = [] {
        auto dir = test::temp_dir("mesh_defects");
        return read_mesh(write(dir, "tetra.obj", kTetraObj).string());
    }();
    TriangleMesh open = m;
    open.triangles.pop_back();  // a hole bounded by 3 edges
    MeshDefects d = analyze_defects(open);
    EXPECT_EQ(d.boundary_edges, 3u);
    EXPECT_FALSE(d.closed_manifold());
    EXPECT_EQ(d.describe(), "3 boundary edges (holes)");

    TriangleMesh fin = m;
    fin.vertices.push_back({1, 1, 1});
    fin.triangles.push_back({1, 2, 4});  // a third triangle on edge (1,2)
    d = analyze_defects(fin);
    EXPECT_EQ(d.nonmanifold_edges, 1u);
    EXPECT_EQ(d.boundary_edges, 2u);
    EXPECT_EQ(d.describe(), "2 boundary edges (holes) and 1 non-manifold edge");

    TriangleMesh flipped = m;
    std::swap(flipped.triangles[0][1], flipped.triangles[0][2]);
    d = analyze_defects(flipped);
    EXPECT_EQ(d.inconsistent_edges, 3u);

    TriangleMesh degenerate = m;
    degenerate.triangles.push_back({0, 0, 1});
    EXPECT_EQ(analyze_defects(degenerate).degenerate_faces, 1u);

    // Two tetrahedra sharing only a vertex: a pinched (non-manifold) vertex.
    TriangleMesh bow = m;
    int base = static_cast<int>(bow.vertices.size());
    for (int v = 1; v < 4; ++v) bow.vertices.push_back(Vec3{0, 0, 0} - m.vertices[v]);
    for (auto t : m.triangles) {
        std::array<int, 3> u;
        for (int c = 0; c < 3; ++c) u[c] = t[c] == 0 ? 0 : base + t[c] - 1;
        bow.triangles.push_back({u[0], u[1], u[2]});
    }
    d = analyze_defects(bow);
    EXPECT_EQ(d.nonmanifold_vertices, 1u);
    EXPECT_EQ(d.boundary_edges, 0u);
    EXPECT_EQ(d.nonmanifold_edges, 0u);
}

struct SharedMesh {
    const char* file;
    std::size_t vertices, faces, boundary_edges;
};

TEST(MeshIo, SharedMeshesHaveTheDocumentedCounts) {
    const SharedMesh meshes[] = {
        {"meshes/armadillo.obj", 14587, 29170, 0},
        {"meshes/bunny_closed.off", 3485, 6966, 0},
        {"meshes/knot.ply", 1440, 2880, 0},
        {"scans/bun_zipper.ply", 35947, 69451, 223},
    };
    for (const auto& s : meshes) {
        STRATA_SKIP_WITHOUT(path, s.file);
        TriangleMesh m = read_mesh(path.string());
        EXPECT_EQ(m.num_vertices(), s.vertices) << s.file;
        EXPECT_EQ(m.num_triangles(), s.faces) << s.file;
        MeshDefects d = analyze_defects(m);
        EXPECT_EQ(d.boundary_edges, s.boundary_edges) << s.file;
        EXPECT_EQ(d.nonmanifold_edges, 0u) << s.file;
        EXPECT_EQ(d.closed_manifold(), s.boundary_edges == 0) << s.file << ": " << d.describe();
        if (s.boundary_edges == 0) {
            EXPECT_GT(m.signed_volume(), 0) << s.file;
        }
    }
    // bun_zipper carries per-vertex confidence, kept as quality.
    STRATA_SKIP_WITHOUT(zipper, "scans/bun_zipper.ply");
    TriangleMesh z = read_mesh(zipper.string());
    ASSERT_TRUE(z.has_quality());
    EXPECT_NEAR(z.quality[0], 0.850855, 1e-6);  // first vertex line of the file
}

}  // namespace
}  // namespace strata
