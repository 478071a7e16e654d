// Output formats checked by the real readers: VTK (Debian python3-vtk9),
// gmsh, tetgen; the .vtu round trip through read_model; atomic writes and
// error messages.
#include <gtest/gtest.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <cstring>

#include "runtime/errors.h"
#include "runtime/lattice_mesher.h"
#include "runtime/model_info.h"
#include "runtime/model_io.h"
#include "runtime/render_png.h"
#include "support/test_support.h"
#include "tet_test_util.h"

namespace strata {
namespace {

namespace fs = std::filesystem;
using namespace strata::test;

const TetModel& sample_model() {
    static TetModel m = [] {
        LatticeOptions o;
        o.progress = false;
        return mesh_lattice(nested_precedence(10), table({"crust", "mantle", "core"}), o);
    }();
    return m;
}

std::map<int, int> material_counts(const TetModel& m) {
    std::map<int, int> c;
    for (MaterialId id : m.tet_material) c[id]++;
    return c;
}

// "key v1 v2 ..." lines -> key -> values
std::map<std::string, std::vector<std::string>> parse_lines(const std::string& out) {
    std::map<std::string, std::vector<std::string>> r;
    std::istringstream in(out);
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream l(line);
        std::string key, w;
        l >> key;
        std::vector<std::string> vals;
        while (l >> w) vals.push_back(w);
        if (key == "count" || key == "volume") key += " " + vals[0], vals.erase(vals.begin());
        r[key] = vals;
    }
    return r;
}

bool have(const char* tool) { return run_command(std::string("command -v ") + tool).exit_code == 0; }

const char* kVtkScript = R"(
import sys, vtk
r = vtk.vtkXMLUnstructuredGridReader(); r.SetFileName(sys.argv[1]); r.Update()
g = r.GetOutput()
print("points", g.GetNumberOfPoints()); print("cells", g.GetNumberOfCells())
print("types", *sorted(set(g.GetCellType(i) for i in range(g.GetNumberOfCells()))))
names = g.GetFieldData().GetAbstractArray("material_names")
print("names", *[names.GetValue(i) for i in range(names.GetNumberOfValues())])
mat = g.GetCellData().GetArray("material")
cnt = {}
for i in range(mat.GetNumberOfTuples()): cnt[int(mat.GetValue(i))] = cnt.get(int(mat.GetValue(i)), 0) + 1
for k in sorted(cnt): print("count", k, cnt[k])
f = vtk.vtkCellSizeFilter(); f.SetInputData(g); f.ComputeVolumeOn(); f.Update()
vol = f.GetOutput().GetCellData().GetArray("Volume")
vs = {}
for i in range(vol.GetNumberOfTuples()): k = int(mat.GetValue(i)); vs[k] = vs.get(k, 0.0) + vol.GetValue(i)
for k in sorted(vs): print("volume", k, repr(vs[k]))
print("minvolume", repr(min(vol.GetValue(i) for i in range(vol.GetNumberOfTuples()))))
c = g.GetPointData().GetArray("color"); print("color0", *[repr(x) for x in c.GetTuple3(0)])
d = g.GetFieldData().GetArray("material_youngs_modulus"); print("youngs", *[repr(d.GetValue(i)) for i in range(d.GetNumberOfTuples())])
)";

const char* kSurfaceScript = R"(
import sys, vtk
name = sys.argv[1]
r = vtk.vtkPLYReader() if name.endswith(".ply") else vtk.vtkOBJReader()
r.SetFileName(name); r.Update()
s = r.GetOutput()
print("points", s.GetNumberOfPoints()); print("cells", s.GetNumberOfCells())
fe = vtk.vtkFeatureEdges(); fe.SetInputData(s); fe.BoundaryEdgesOn(); fe.NonManifoldEdgesOn()
fe.FeatureEdgesOff(); fe.ManifoldEdgesOff(); fe.Update()
print("open_edges", fe.GetOutput().GetNumberOfCells())
m = vtk.vtkMassProperties(); m.SetInputData(s); m.Update()
print("area", repr(m.GetSurfaceArea())); print("enclosed", repr(m.GetVolume()))
c = s.GetPointData().GetScalars()
print("colors", 0 if c is None else c.GetNumberOfComponents())
)";

std::string python() { return STRATA_PYTHON; }

bool have_vtk() {
    static int ok = -1;
    if (ok < 0) ok = run_command(python() + " -c 'import vtk'").exit_code == 0;
    return ok == 1;
}

TEST(ExportVtu, VtkReadsCellsPointsMaterialsAndVolumes) {
    if (!have_vtk()) GTEST_SKIP() << "needs " << python() << " with python3-vtk9";
    const TetModel& m = sample_model();
    fs::path dir = temp_dir("vtu");
    write_file(dir / "check.py", kVtkScript);
    write_model(m, (dir / "m.vtu").string());
    RunResult r = run_command(python() + " check.py m.vtu", dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto v = parse_lines(r.out);
    EXPECT_EQ(v["points"], std::vector<std::string>{std::to_string(m.num_vertices())});
    EXPECT_EQ(v["cells"], std::vector<std::string>{std::to_string(m.num_tets())});
    EXPECT_EQ(v["types"], std::vector<std::string>{"10"});
    EXPECT_EQ(v["names"], (std::vector<std::string>{"crust", "mantle", "core"}));
    auto want = material_counts(m);
    auto vols = material_volumes(m);
    for (auto [id, n] : want) {
        EXPECT_EQ(v["count " + std::to_string(id)], std::vector<std::string>{std::to_string(n)});
        EXPECT_NEAR(std::stod(v["volume " + std::to_string(id)].at(0)), vols[id], 1e-9 * std::abs(vols[id]));
    }
    EXPECT_GT(std::stod(v["minvolume"].at(0)), 0.0);  // VTK agrees on the orientation
    for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(std::stof(v["color0"].at(k)), m.colors[0][k]);
    for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(std::stod(v["youngs"].at(k)), m.materials[k].youngs_modulus);
}

TEST(ExportVtu, RoundTripRestoresEverything) {
    TetModel m = sample_model();
    m.blend_tet_params(5, m.materials[2], 0.5);  // per-tet parameters survive too
    m.blend_vertex_color(3, {1, 0, 0}, 0.7);
    fs::path p = temp_dir("vtu_rt") / "m.vtu";
    write_model(m, p.string());
    TetModel r = read_model(p.string());
    EXPECT_TRUE(r.tets == m.tets);
    EXPECT_TRUE(r.positions == m.positions);
    EXPECT_TRUE(r.tet_material == m.tet_material);
    EXPECT_TRUE(r.colors == m.colors);
    EXPECT_TRUE(r.neighbors == m.neighbors);
    EXPECT_EQ(r.boundary.size(), m.boundary.size());
    ASSERT_EQ(r.tet_params.size(), m.tet_params.size());
    for (std::size_t t = 0; t < m.tet_params.size(); ++t) {
        EXPECT_EQ(r.tet_params[t].density, m.tet_params[t].density);
        EXPECT_EQ(r.tet_params[t].youngs_modulus, m.tet_params[t].youngs_modulus);
        EXPECT_EQ(r.tet_params[t].poisson_ratio, m.tet_params[t].poisson_ratio);
        EXPECT_EQ(r.tet_params[t].toughness, m.tet_params[t].toughness);
    }
    ASSERT_EQ(r.materials.size(), m.materials.size());
    for (int i = 0; i < m.materials.size(); ++i) {
        const Material &a = m.materials[i], &b = r.materials[i];
        EXPECT_EQ(a.name, b.name);
        EXPECT_TRUE(a.color == b.color);
        EXPECT_EQ(a.density, b.density);
        EXPECT_EQ(a.youngs_modulus, b.youngs_modulus);
        EXPECT_EQ(a.poisson_ratio, b.poisson_ratio);
        EXPECT_EQ(a.toughness, b.toughness);
        EXPECT_EQ(a.shininess, b.shininess);
    }
}

TEST(ExportVtu, ReadsVtkWrittenCompressedFiles) {
    if (!have_vtk()) GTEST_SKIP() << "needs " << python() << " with python3-vtk9";
    // VTK re-writes our file with its own writer (zlib, raw appended, UInt32
    // headers); read_model must load the same mesh.
    const TetModel& m = sample_model();
    fs::path dir = temp_dir("vtu_vtk");
    write_model(m, (dir / "m.vtu").string());
    write_file(dir / "rewrite.py", R"(
import vtk
r = vtk.vtkXMLUnstructuredGridReader(); r.SetFileName("m.vtu"); r.Update()
w = vtk.vtkXMLUnstructuredGridWriter(); w.SetFileName("v.vtu"); w.SetInputData(r.GetOutput())
w.SetDataModeToAppended(); w.EncodeAppendedDataOff(); w.SetHeaderTypeToUInt32(); w.Write()
)");
    RunResult r = run_command(python() + " rewrite.py", dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    TetModel v = read_model((dir / "v.vtu").string());
    EXPECT_TRUE(v.tets == m.tets);
    EXPECT_TRUE(v.tet_material == m.tet_material);
    EXPECT_EQ(v.materials.size(), 3);
    EXPECT_EQ(v.materials[1].name, "mantle");
    for (int32_t i = 0; i < m.num_vertices(); ++i) ASSERT_EQ(v.positions[i], m.positions[i]);
}

TEST(ExportGmsh, GmshLoadsElementsAndPhysicalNames) {
    if (!have("gmsh")) GTEST_SKIP() << "gmsh not installed";
    const TetModel& m = sample_model();
    fs::path dir = temp_dir("msh");
    write_model(m, (dir / "m.msh").string());
    // gmsh reads our 4.1 file and re-writes it in its 2.2 format, which we parse
    RunResult r = run_command("gmsh m.msh -0 -format msh22 -o back.msh", dir);
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    std::istringstream in(read_file(dir / "back.msh"));
    std::string line;
    std::map<int, std::string> names;
    std::map<int, int> per_phys;
    int total = -1;
    while (std::getline(in, line)) {
        if (line == "$PhysicalNames") {
            int n;
            in >> n;
            for (int i = 0; i < n; ++i) {
                int dim, tag;
                std::string name;
                in >> dim >> tag >> name;
                EXPECT_EQ(dim, 3);
                names[tag] = name.substr(1, name.size() - 2);
            }
        } else if (line == "$Elements") {
            in >> total;
            for (int i = 0; i < total; ++i) {
                int id, type, ntags, phys, elem, a, b, c, d;
                in >> id >> type >> ntags >> phys >> elem >> a >> b >> c >> d;
                EXPECT_EQ(type, 4);  // 4-node tetrahedron
                per_phys[phys]++;
            }
        }
    }
    EXPECT_EQ(total, m.num_tets());
    for (auto [id, n] : material_counts(m)) {
        EXPECT_EQ(names[id + 1], m.materials[id].name);
        EXPECT_EQ(per_phys[id + 1], n);
    }
}

TEST(ExportMedit, GmshLoadsMeditReferences) {
    if (!have("gmsh")) GTEST_SKIP() << "gmsh not installed";
    const TetModel& m = sample_model();
    fs::path dir = temp_dir("medit");
    write_model(m, (dir / "m.mesh").string());
    RunResult r = run_command("gmsh m.mesh -0 -format msh22 -o back.msh", dir);
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    std::istringstream in(read_file(dir / "back.msh"));
    std::string line;
    std::map<int, int> per_ref;
    int total = -1;
    while (std::getline(in, line))
        if (line == "$Elements") {
            in >> total;
            for (int i = 0; i < total; ++i) {
                int id, type, ntags, phys, elem, a, b, c, d;
                in >> id >> type >> ntags >> phys >> elem >> a >> b >> c >> d;
                per_ref[elem]++;
            }
        }
    EXPECT_EQ(total, m.num_tets());
    for (auto [id, n] : material_counts(m)) EXPECT_EQ(per_ref[id + 1], n);
}

TEST(ExportTetgen, TetgenReconstructsAndFindsTheMeshConsistent) {
    if (!have("tetgen")) GTEST_SKIP() << "tetgen not installed";
    const TetModel& m = sample_model();
    fs::path dir = temp_dir("tetgen");
    write_model(m, (dir / "m.node").string());
    ASSERT_TRUE(fs::exists(dir / "m.ele"));
    RunResult r = run_command("tetgen -rC m.node", dir);
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("Input tetrahedra: " + std::to_string(m.num_tets())), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("Input points: " + std::to_string(m.num_vertices())), std::string::npos);
    EXPECT_NE(r.out.find("the mesh appears to be consistent"), std::string::npos) << r.out;
    // tetgen's own output keeps the region attribute of every tet
    std::istringstream in(read_file(dir / "m.1.ele"));
    int n, per, attrs;
    in >> n >> per >> attrs;
    ASSERT_EQ(n, m.num_tets());
    ASSERT_EQ(attrs, 1);
    std::map<int, int> per_region;
    for (int i = 0; i < n; ++i) {
        int id, a, b, c, d;
        double region;
        in >> id >> a >> b >> c >> d >> region;
        per_region[static_cast<int>(region)]++;
    }
    for (auto [id, cnt] : material_counts(m)) EXPECT_EQ(per_region[id + 1], cnt);
}

TEST(ExportTetgen, EleExtensionWritesBoth) {
    fs::path dir = temp_dir("tetgen_ele");
    write_model(sample_model(), (dir / "x.ele").string());
    EXPECT_TRUE(fs::exists(dir / "x.node"));
    EXPECT_TRUE(fs::exists(dir / "x.ele"));
}

TEST(ExportSurface, BoundaryObjAndPlyAreClosedAndColoured) {
    if (!have_vtk()) GTEST_SKIP() << "needs " << python() << " with python3-vtk9";
    const TetModel& m = sample_model();
    fs::path dir = temp_dir("surf");
    write_file(dir / "surf.py", kSurfaceScript);
    SurfaceMesh b = m.boundary_surface();
    for (const char* f : {"b.obj", "b.ply"}) {
        write_model(m, (dir / f).string());
        RunResult r = run_command(python() + " surf.py " + f, dir);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        auto v = parse_lines(r.out);
        EXPECT_EQ(v["points"].at(0), std::to_string(b.positions.size())) << f;
        EXPECT_EQ(v["cells"].at(0), std::to_string(b.triangles.size())) << f;
        EXPECT_EQ(v["open_edges"].at(0), "0") << f;
        EXPECT_NEAR(std::stod(v["area"].at(0)), b.area(), 1e-4 * b.area()) << f;
        EXPECT_NEAR(std::stod(v["enclosed"].at(0)), ball_volume(1.0), 0.05 * ball_volume(1.0)) << f;
        if (std::string(f) == "b.ply") {
            EXPECT_EQ(v["colors"].at(0), "3");
        }
    }
}

TEST(ExportSurface, WriteSurfacesGivesEveryInterfaceAndMaterialBoundary) {
    const TetModel& m = sample_model();
    fs::path dir = temp_dir("surfaces") / "out";
    auto written = write_surfaces(m, dir.string());
    std::set<std::string> files;
    for (auto& e : fs::directory_iterator(dir)) files.insert(e.path().filename().string());
    EXPECT_EQ(files, (std::set<std::string>{"crust.ply", "mantle.ply", "core.ply", "crust__mantle.ply",
                                             "mantle__core.ply"}));
    EXPECT_EQ(written.size(), files.size());
    if (!have_vtk()) return;
    write_file(dir / "surf.py", kSurfaceScript);
    for (const char* f : {"crust.ply", "mantle__core.ply", "core.ply"}) {
        RunResult r = run_command(python() + " surf.py " + f, dir);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        auto v = parse_lines(r.out);
        EXPECT_EQ(v["open_edges"].at(0), "0") << f;  // nested spheres: every surface closed
    }
    // the core/mantle interface is the core's boundary: same area
    RunResult a = run_command(python() + " surf.py core.ply", dir), b = run_command(python() + " surf.py mantle__core.ply", dir);
    EXPECT_NEAR(std::stod(parse_lines(a.out)["area"].at(0)), std::stod(parse_lines(b.out)["area"].at(0)), 1e-6);
}

TEST(ExportErrors, UnknownExtensionAndMissingFolder) {
    const TetModel& m = sample_model();
    try {
        write_model(m, "/tmp/x.xyz");
        FAIL();
    } catch (const RuntimeError& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput);
        EXPECT_STREQ(e.what(), "unknown output format '.xyz'; use .vtu, .msh, .mesh, .node, .obj or .ply");
    }
    for (const char* ext : {".vtu", ".msh", ".mesh", ".node", ".obj", ".ply"}) {
        std::string p = "/nonexistent-strata-dir/m" + std::string(ext);
        try {
            write_model(m, p);
            FAIL() << ext;
        } catch (const RuntimeError& e) {
            EXPECT_EQ(e.kind(), ErrorKind::CannotCreate) << ext;
            EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
        }
    }
}

TEST(ExportErrors, WritesLeaveNoTemporaryFilesAndReplaceAtomically) {
    const TetModel& m = sample_model();
    fs::path dir = temp_dir("atomic");
    write_file(dir / "m.vtu", "old contents");
    for (const char* f : {"m.vtu", "m.msh", "m.mesh", "m.node", "m.obj", "m.ply"}) write_model(m, (dir / f).string());
    std::set<std::string> files;
    for (auto& e : fs::directory_iterator(dir)) files.insert(e.path().filename().string());
    EXPECT_EQ(files, (std::set<std::string>{"m.vtu", "m.msh", "m.mesh", "m.node", "m.ele", "m.obj", "m.ply"}));
    EXPECT_NE(read_file(dir / "m.vtu").substr(0, 5), "old c");
    // a tetgen pair whose .ele cannot be created leaves no .node either
    fs::create_directory(dir / "blocked.ele");  // a folder where the .ele should go
    EXPECT_THROW(write_model(m, (dir / "blocked.node").string()), RuntimeError);
    EXPECT_FALSE(fs::exists(dir / "blocked.node"));
    for (auto& e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST(ImportVtu, ErrorsNameThePath) {
    fs::path dir = temp_dir("badvtu");
    try {
        read_model((dir / "missing.vtu").string());
        FAIL();
    } catch (const RuntimeError& e) {
        EXPECT_EQ(e.kind(), ErrorKind::MissingInput);
        EXPECT_NE(std::string(e.what()).find("missing.vtu"), std::string::npos);
    }
    write_file(dir / "junk.vtu", "this is not xml");
    try {
        read_model((dir / "junk.vtu").string());
        FAIL();
    } catch (const RuntimeError& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput);
        EXPECT_NE(std::string(e.what()).find("junk.vtu"), std::string::npos);
    }
}


TEST(ModelInfo, CountsVolumesAndJsonAgreeWithTheModel) {
    const TetModel& m = sample_model();
    ModelInfo info = model_info(m);
    std::size_t total = 0;
    auto vols = material_volumes(m);
    for (int i = 0; i < 3; ++i) {
        total += info.materials[i].tets;
        EXPECT_NEAR(info.materials[i].volume, vols[i], 1e-9);
        std::set<int32_t> vs;
        for (int32_t t = 0; t < m.num_tets(); ++t)
            if (m.tet_material[t] == i) vs.insert(m.tets[t].begin(), m.tets[t].end());
        EXPECT_EQ(info.materials[i].vertices, vs.size());
    }
    EXPECT_EQ(total, static_cast<std::size_t>(m.num_tets()));
    std::string text = model_info_text(m);
    EXPECT_NE(text.find("conformity    conforming"), std::string::npos) << text;
    EXPECT_NE(text.find("mantle"), std::string::npos);
    if (!have_vtk()) return;  // the Debian python also has json: parse with it
    fs::path dir = temp_dir("info");
    write_file(dir / "info.json", model_info_json(m));
    write_file(dir / "j.py", R"(
import json
d = json.load(open("info.json"))
print("tets", d["tets"]); print("conforming", d["conforming"])
print("names", *[x["name"] for x in d["materials"]])
print("hist", sum(d["radius_ratio"]["histogram"]))
print("dmin", d["dihedral_deg"]["min"])
)");
    RunResult r = run_command(python() + " j.py", dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto v = parse_lines(r.out);
    EXPECT_EQ(v["tets"].at(0), std::to_string(m.num_tets()));
    EXPECT_EQ(v["conforming"].at(0), "True");
    EXPECT_EQ(v["names"], (std::vector<std::string>{"crust", "mantle", "core"}));
    EXPECT_EQ(v["hist"].at(0), std::to_string(m.num_tets()));
    EXPECT_GT(std::stod(v["dmin"].at(0)), 0.0);
}

TetModel coloured_planet() {
    MaterialTable t;
    Material a;
    a.name = "crust", a.color = {0.8, 0.25, 0.2}, t.add(a);
    a.name = "mantle", a.color = {0.7, 0.4, 0.1}, t.add(a);
    a.name = "core", a.color = {0.1, 0.9, 0.1}, t.add(a);
    LatticeOptions o;
    o.progress = false;
    return mesh_lattice(nested_precedence(16), t, o);
}

std::size_t green_pixels(const std::vector<uint8_t>& rgb) {
    std::size_t n = 0;
    for (std::size_t i = 0; i + 2 < rgb.size(); i += 3)
        n += rgb[i + 1] > 60 && rgb[i + 1] > 1.6 * rgb[i] && rgb[i + 1] > 1.6 * rgb[i + 2];
    return n;
}

TEST(RenderPng, CutAwayShowsTheCoreAndThePngDecodes) {
    TetModel m = coloured_planet();
    RenderOptions o;
    o.width = 160, o.height = 120;
    std::vector<uint8_t> plain = render_rgb(m, o);
    o.cut_away = true;
    std::vector<uint8_t> cut = render_rgb(m, o);
    EXPECT_EQ(green_pixels(plain), 0u);      // the core is hidden inside
    EXPECT_GT(green_pixels(cut), 300u);      // and shows on the section
    // the model covers the centre, the corners show the background
    auto px = [&](const std::vector<uint8_t>& im, int x, int y) { return &im[(static_cast<std::size_t>(y) * 160 + x) * 3]; };
    EXPECT_NE(std::memcmp(px(plain, 80, 60), px(plain, 0, 60), 3), 0);
    EXPECT_EQ(std::memcmp(px(plain, 0, 0), px(cut, 0, 0), 3), 0);
    // decode the file with zlib: chunk CRCs and pixels must match
    fs::path p = temp_dir("png") / "cut.png";
    render_png(m, p.string(), o);
    std::string f = read_file(p);
    ASSERT_EQ(f.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    std::size_t pos = 8;
    std::string idat;
    int w = 0, h = 0;
    auto be32 = [&](std::size_t i) {
        return (uint32_t(uint8_t(f[i])) << 24) | (uint32_t(uint8_t(f[i + 1])) << 16) | (uint32_t(uint8_t(f[i + 2])) << 8) |
               uint32_t(uint8_t(f[i + 3]));
    };
    while (pos + 12 <= f.size()) {
        uint32_t len = be32(pos);
        std::string type = f.substr(pos + 4, 4);
        uint32_t crc = crc32(0, reinterpret_cast<const Bytef*>(f.data() + pos + 4), len + 4);
        EXPECT_EQ(crc, be32(pos + 8 + len)) << type;
        if (type == "IHDR") w = static_cast<int>(be32(pos + 8)), h = static_cast<int>(be32(pos + 12));
        if (type == "IDAT") idat += f.substr(pos + 8, len);
        pos += 12 + len;
    }
    ASSERT_EQ(w, 160);
    ASSERT_EQ(h, 120);
    std::vector<uint8_t> raw(static_cast<std::size_t>(h) * (1 + 3 * w));
    uLongf n = raw.size();
    ASSERT_EQ(uncompress(raw.data(), &n, reinterpret_cast<const Bytef*>(idat.data()), idat.size()), Z_OK);
    ASSERT_EQ(n, raw.size());
    for (int y = 0; y < h; ++y) {
        ASSERT_EQ(raw[static_cast<std::size_t>(y) * (1 + 3 * w)], 0);  // filter: none
        ASSERT_EQ(std::memcmp(&raw[static_cast<std::size_t>(y) * (1 + 3 * w) + 1], &cut[static_cast<std::size_t>(y) * 3 * w], 3 * w), 0);
    }
}

TEST(RenderPng, ErrorsNameThePath) {
    try {
        render_png(sample_model(), "/nonexistent-strata-dir/x.png");
        FAIL();
    } catch (const RuntimeError& e) {
        EXPECT_EQ(e.kind(), ErrorKind::CannotCreate);
        EXPECT_NE(std::string(e.what()).find("/nonexistent-strata-dir/x.png"), std::string::npos);
    }
    RenderOptions o;
    o.width = 0;
    EXPECT_THROW(render_rgb(sample_model(), o), RuntimeError);
}


TEST(ExportEmpty, EmptyModelWritesEveryFormatAndReadsBack) {
    TetModel m;
    m.materials = table({"only"});
    fs::path dir = temp_dir("empty");
    for (const char* f : {"e.vtu", "e.msh", "e.mesh", "e.node", "e.obj", "e.ply"}) write_model(m, (dir / f).string());
    render_png(m, (dir / "e.png").string());
    TetModel r = read_model((dir / "e.vtu").string());
    EXPECT_EQ(r.num_tets(), 0);
    EXPECT_EQ(r.materials.size(), 1);
    EXPECT_NE(model_info_text(m).find("tets          0"), std::string::npos);
    if (have_vtk()) {
        write_file(dir / "check.py", kVtkScript);
        RunResult v = run_command(python() + " -c \"import vtk; r=vtk.vtkXMLUnstructuredGridReader(); r.SetFileName('e.vtu'); "
                                             "r.Update(); print(r.GetOutput().GetNumberOfCells())\"", dir);
        EXPECT_EQ(v.exit_code, 0) << v.err;
        EXPECT_EQ(v.out, "0\n");
    }
}

}  // namespace
}  // namespace strata
