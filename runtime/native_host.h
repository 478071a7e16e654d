// The host side of the script API: the tables Lookup reads (the run's
// materials and numbers) and the StrataHost function table handed to modules.
//
// A NativeEnvironment is filled while the script is bound (single-threaded)
// and only read while functions run; calls reach it through the StrataEnv
// passed to every entry point, so nothing global is shared between runs.
#pragma once
#include <deque>
#include <map>
#include <memory>
#include <cstdint>
#include <string>

#include "runtime/material.h"
#include "runtime/native_module.h"

namespace strata {

class NativeEnvironment {
public:
    explicit NativeEnvironment(std::shared_ptr<const NativeModule> module = nullptr);

    // Binding time only (not while functions run).
    void add_material(const std::string& name, MaterialId id);  // Lookup("name")
    void add_number(const std::string& name, double value);     // LookupFloat("name")
    void add_non_material(const std::string& name, const std::string& what);  // for a clear Lookup error
    // The Material* a script function sees for `id` (kNoMaterial: nullptr).
    void* material_handle(MaterialId id);

    // Call time. The material a handle a function returned stands for
    // (nullptr: kNoMaterial); throws RuntimeError if it is no handle of ours.
    MaterialId material_of(const void* handle) const;
    void* find_material(const std::string& name, std::string* error) const;
    bool find_number(const std::string& name, double* out, std::string* error) const;
    const NativeFunction* find_function(const std::string& name, std::string* error) const;

    StrataEnv env() const { return StrataEnv{native_host(), this}; }
    const NativeModule* module() const { return module_.get(); }

private:
    struct Handle {
        std::uint64_t magic;
        MaterialId id;
    };
    static constexpr std::uint64_t kMagic = 0x5354524154414d41ull;  // "STRATAMA"
    std::shared_ptr<const NativeModule> module_;
    std::deque<Handle> handles_;  // stable addresses: handles are pointers to elements
    std::map<MaterialId, Handle*> by_id_;
    std::map<std::string, Handle*> materials_;
    std::map<std::string, double> numbers_;
    std::map<std::string, std::string> others_;
};

}  // namespace strata
