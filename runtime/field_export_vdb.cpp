#include <openvdb/openvdb.h>
#include <openvdb/tools/SignedFloodFill.h>

#include <cmath>
#include <filesystem>
#include <mutex>

#include "runtime/atomic_file.h"
#include "runtime/errors.h"
#include "runtime/field_export.h"

namespace strata {
namespace {

void init_openvdb() {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

openvdb::math::Transform::Ptr transform_of(const Grid& grid) {
    auto xform = openvdb::math::Transform::createLinearTransform(grid.h);
    xform->postTranslate(openvdb::Vec3d(grid.origin.x, grid.origin.y, grid.origin.z));
    return xform;
}

}  // namespace

void write_field_vdb(const std::string& path, const Grid& grid, const std::vector<float>& values,
                     double half_width_voxels, const std::string& name) {
    if (values.size() != grid.size())
        throw RuntimeError(ErrorKind::BadInput, path + ": " + std::to_string(values.size()) +
                                                    " values for a grid of " + std::to_string(grid.size()) + " vertices");
    if (!(half_width_voxels > 0)) throw RuntimeError(ErrorKind::BadInput, path + ": the level set half width must be positive");
    init_openvdb();
    const float background = static_cast<float>(half_width_voxels * grid.h);
    auto vdb = openvdb::FloatGrid::create(background);
    vdb->setTransform(transform_of(grid));
    vdb->setGridClass(openvdb::GRID_LEVEL_SET);
    vdb->setName(name);
    {
        auto acc = vdb->getAccessor();
        for (int k = 0; k < grid.nz; ++k)
            for (int j = 0; j < grid.ny; ++j)
                for (int i = 0; i < grid.nx; ++i) {
                    float v = values[grid.index(i, j, k)];
                    if (std::isnan(v))
                        throw RuntimeError(ErrorKind::Internal, path + ": NaN in the sampled field at vertex (" +
                                                                    std::to_string(i) + ", " + std::to_string(j) + ", " +
                                                                    std::to_string(k) + ")");
                    if (std::fabs(v) < background) acc.setValue(openvdb::Coord(i, j, k), v);
                }
    }
    openvdb::tools::signedFloodFill(vdb->tree());
    const std::string tmp = temporary_path_for(path);
    try {
        openvdb::io::File file(tmp);
        openvdb::GridPtrVec grids{vdb};
        file.write(grids);
        file.close();
    } catch (const std::exception& e) {
        std::error_code ec;
        std::filesystem::remove(tmp, ec);
        throw RuntimeError(ErrorKind::CannotCreate, path + ": cannot write the VDB file (" + e.what() + ")");
    }
    publish_temporary(tmp, path);
}

std::vector<float> read_field_vdb(const std::string& path, const Grid& grid, const std::string& name) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw RuntimeError(ErrorKind::MissingInput, path + ": no such file");
    init_openvdb();
    openvdb::FloatGrid::Ptr vdb;
    try {
        openvdb::io::File file(path);
        file.open();
        for (auto it = file.beginName(); it != file.endName(); ++it) {
            if (!name.empty() && it.gridName() != name) continue;
            auto base = file.readGrid(it.gridName());
            vdb = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
            if (vdb) break;
        }
        file.close();
    } catch (const std::exception& e) {
        throw RuntimeError(ErrorKind::BadInput, path + ": not a readable VDB file (" + e.what() + ")");
    }
    if (!vdb) throw RuntimeError(ErrorKind::BadInput, path + ": no float grid" + (name.empty() ? "" : " named " + name));
    std::vector<float> out(grid.size());
    auto acc = vdb->getConstAccessor();
    const auto& xf = vdb->transform();
    for (int k = 0; k < grid.nz; ++k)
        for (int j = 0; j < grid.ny; ++j)
            for (int i = 0; i < grid.nx; ++i) {
                Vec3 p = grid.point(i, j, k);
                openvdb::Coord c = openvdb::Coord::round(xf.worldToIndex(openvdb::Vec3d(p.x, p.y, p.z)));
                out[grid.index(i, j, k)] = acc.getValue(c);
            }
    return out;
}

}  // namespace strata
