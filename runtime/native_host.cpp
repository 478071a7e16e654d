#include "runtime/native_host.h"

#include <cstring>

#include "runtime/noise.h"

namespace strata {
namespace {

void put(const std::string& message, char* err, size_t errlen) {
    if (!err || errlen == 0) return;
    std::strncpy(err, message.c_str(), errlen - 1);
    err[errlen - 1] = '\0';
}

const NativeEnvironment& self(const void* ctx) { return *static_cast<const NativeEnvironment*>(ctx); }

void* host_lookup_material(const void* ctx, const char* name, char* err, size_t errlen) {
    std::string e;
    void* m = self(ctx).find_material(name ? name : "", &e);
    if (!m) put(e, err, errlen);
    return m;
}

int host_lookup_number(const void* ctx, const char* name, double* out, char* err, size_t errlen) {
    std::string e;
    if (self(ctx).find_number(name ? name : "", out, &e)) return 0;
    put(e, err, errlen);
    return 1;
}

void* host_lookup_function(const void* ctx, const char* name, char* err, size_t errlen) {
    std::string e;
    const NativeFunction* f = self(ctx).find_function(name ? name : "", &e);
    if (!f) put(e, err, errlen);
    return const_cast<NativeFunction*>(f);
}

double host_noise(double x, double y, double z) { return perlin_noise(Vec3{x, y, z}); }
double host_turbulence(double x, double y, double z, int octaves) { return turbulence(Vec3{x, y, z}, octaves); }

const StrataHost kHost = {STRATA_ABI_VERSION, host_lookup_material, host_lookup_number, host_lookup_function,
                          host_noise, host_turbulence};

}  // namespace

const StrataHost* native_host() { return &kHost; }

NativeEnvironment::NativeEnvironment(std::shared_ptr<const NativeModule> module) : module_(std::move(module)) {}

void* NativeEnvironment::material_handle(MaterialId id) {
    if (id == kNoMaterial) return nullptr;
    auto it = by_id_.find(id);
    if (it != by_id_.end()) return it->second;
    handles_.push_back(Handle{kMagic, id});
    by_id_[id] = &handles_.back();
    return &handles_.back();
}

void NativeEnvironment::add_material(const std::string& name, MaterialId id) {
    void* h = material_handle(id);
    if (h) materials_[name] = static_cast<Handle*>(h);
}

void NativeEnvironment::add_number(const std::string& name, double value) { numbers_[name] = value; }

void NativeEnvironment::add_non_material(const std::string& name, const std::string& what) { others_[name] = what; }

MaterialId NativeEnvironment::material_of(const void* handle) const {
    if (!handle) return kNoMaterial;
    // The handle came from script code: it is checked before it is trusted
    // (the caller runs this inside the fault guard, so even a wild pointer
    // ends as a reported crash of the function).
    const Handle* h = static_cast<const Handle*>(handle);
    if (h->magic != kMagic)
        throw RuntimeError(ErrorKind::BadInput,
                           "returned a Material* that is neither from Lookup(\"NAME\") nor a material argument");
    return h->id;
}

void* NativeEnvironment::find_material(const std::string& name, std::string* error) const {
    auto it = materials_.find(name);
    if (it != materials_.end()) return it->second;
    if (numbers_.count(name))
        *error = "Lookup(\"" + name + "\"): '" + name + "' is a number, not a material (use LookupFloat)";
    else if (auto o = others_.find(name); o != others_.end())
        *error = "Lookup(\"" + name + "\"): '" + name + "' is " + o->second + ", not a material";
    else
        *error = "Lookup(\"" + name + "\"): the script defines no material '" + name + "'";
    return nullptr;
}

bool NativeEnvironment::find_number(const std::string& name, double* out, std::string* error) const {
    auto it = numbers_.find(name);
    if (it != numbers_.end()) {
        *out = it->second;
        return true;
    }
    if (materials_.count(name))
        *error = "LookupFloat(\"" + name + "\"): '" + name + "' is a material, not a number (use Lookup)";
    else if (auto o = others_.find(name); o != others_.end())
        *error = "LookupFloat(\"" + name + "\"): '" + name + "' is " + o->second + ", not a number";
    else
        *error = "LookupFloat(\"" + name + "\"): the script defines no number '" + name + "'";
    return false;
}

const NativeFunction* NativeEnvironment::find_function(const std::string& name, std::string* error) const {
    const NativeFunction* f = module_ ? module_->find(name) : nullptr;
    if (!f) *error = "Lookup(\"" + name + "\"): the script defines no C++ function '" + name + "' that can be loaded";
    return f;
}

}  // namespace strata
