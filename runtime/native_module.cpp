#include "runtime/native_module.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "runtime/atomic_file.h"
#include "runtime/native_header.h"

extern char** environ;

namespace strata {
namespace fs = std::filesystem;
namespace {

// 128-bit key from two independent 64-bit FNV-1a style hashes (different
// offsets and a final avalanche): enough to tell cached modules apart; a
// loaded module is also checked against the functions it should declare.
struct Hasher {
    std::uint64_t a = 0xcbf29ce484222325ull, b = 0x84222325cbf29ce4ull;
    void add(const std::string& s) {
        for (unsigned char c : s) {
            a = (a ^ c) * 0x100000001b3ull;
            b = (b ^ c) * 0x00000100000001b3ull ^ (b >> 29);
        }
        // Separate fields so ("ab","c") and ("a","bc") differ.
        a = (a ^ 0xff) * 0x100000001b3ull;
        b = (b ^ 0xfe) * 0x100000001b3ull;
    }
    static std::uint64_t mix(std::uint64_t x) {
        x ^= x >> 33;
        x *= 0xff51afd7ed558ccdull;
        x ^= x >> 33;
        x *= 0xc4ceb9fe1a85ec53ull;
        x ^= x >> 33;
        return x;
    }
    std::string hex() const {
        char buf[40];
        std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(mix(a)),
                      static_cast<unsigned long long>(mix(b)));
        return buf;
    }
};

std::vector<std::string> split_words(const std::string& s) {
    std::vector<std::string> out;
    std::istringstream in(s);
    std::string w;
    while (in >> w) out.push_back(w);
    return out;
}

std::string find_in_path(const std::string& program) {
    if (program.find('/') != std::string::npos) return program;
    const char* path = std::getenv("PATH");
    std::string dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
    std::size_t start = 0;
    while (start <= dirs.size()) {
        std::size_t end = dirs.find(':', start);
        if (end == std::string::npos) end = dirs.size();
        std::string dir = dirs.substr(start, end - start);
        if (dir.empty()) dir = ".";
        std::string candidate = dir + "/" + program;
        if (access(candidate.c_str(), X_OK) == 0) return candidate;
        start = end + 1;
    }
    return "";
}

struct Compiler {
    std::vector<std::string> argv0;  // the command words ("ccache", "c++")
    std::string identity;            // resolved paths, sizes, modification times
    bool clang = false;
    std::string display;             // as given
};

Compiler resolve_compiler(const NativeBuildOptions& options) {
    Compiler c;
    std::string spec = options.compiler;
    if (spec.empty()) {
        const char* env = std::getenv("STRATA_CXX");
        spec = env && *env ? env : "c++";
    }
    c.display = spec;
    c.argv0 = split_words(spec);
    if (c.argv0.empty()) c.argv0.push_back("c++");
    for (std::size_t i = 0; i < c.argv0.size(); ++i) {
        const std::string& word = c.argv0[i];
        std::string path = word[0] == '-' ? "" : find_in_path(word);
        if (i == 0 && path.empty())
            throw RuntimeError(ErrorKind::Internal,
                               "cannot find the C++ compiler '" + word +
                                   "' to build the script's C++ functions (install g++, or set STRATA_CXX)");
        std::error_code ec;
        std::string real = path.empty() ? word : fs::weakly_canonical(path, ec).string();
        if (ec) real = path;
        struct stat st = {};
        std::string id = real;
        if (!path.empty() && stat(real.c_str(), &st) == 0)
            id += ":" + std::to_string(st.st_size) + ":" + std::to_string(st.st_mtim.tv_sec) + "." +
                  std::to_string(st.st_mtim.tv_nsec);
        c.identity += id + " ";
        std::string base = fs::path(real).filename().string();
        if (base.find("clang") != std::string::npos) c.clang = true;
    }
    return c;
}

std::vector<std::string> compile_flags(const Compiler& c, const NativeBuildOptions& options) {
    std::vector<std::string> f = {"-std=c++17", "-O2", "-shared", "-fPIC", "-fvisibility=hidden",
                                  "-fvisibility-inlines-hidden", "-Werror=return-type", "-Wl,--no-undefined"};
    if (c.clang) {
        f.insert(f.end(), {"-fno-color-diagnostics", "-fno-caret-diagnostics"});
    } else {
        f.insert(f.end(), {"-fdiagnostics-color=never", "-fno-diagnostics-show-caret",
                           "-fdiagnostics-column-unit=byte"});
    }
    f.insert(f.end(), options.extra_flags.begin(), options.extra_flags.end());
    return f;
}

std::string join(const std::vector<std::string>& words) {
    std::string s;
    for (auto& w : words) s += (s.empty() ? "" : " ") + w;
    return s;
}

void make_dirs(const std::string& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir))
        throw RuntimeError(ErrorKind::CannotCreate, "cannot create the native-module cache '" + dir + "': " +
                                                        (ec ? ec.message() : std::string("not a directory")) +
                                                        " (set XDG_CACHE_HOME to a writable folder)");
}

std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

void write_text_if_changed(const std::string& path, std::string_view text) {
    std::error_code ec;
    if (fs::exists(path, ec) && read_text(path) == text) return;
    write_file_atomically(path, [&](std::ostream& out) { out.write(text.data(), static_cast<std::streamsize>(text.size())); });
}

// Runs argv with stdout and stderr into `log`; returns the exit status (-1
// when it could not start, with errno text in *why).
int run_process(const std::vector<std::string>& argv, const std::string& log, std::string* why) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    // Messages in plain ASCII (no locale quotes), whatever the user's locale.
    std::vector<std::string> env_store;
    for (char** e = environ; e && *e; ++e)
        if (std::strncmp(*e, "LC_ALL=", 7) != 0 && std::strncmp(*e, "LANG=", 5) != 0 &&
            std::strncmp(*e, "LANGUAGE=", 9) != 0)
            env_store.push_back(*e);
    env_store.push_back("LC_ALL=C");
    std::vector<char*> envp;
    for (auto& s : env_store) envp.push_back(s.data());
    envp.push_back(nullptr);
    std::vector<std::string> args = argv;
    std::vector<char*> cargv;
    for (auto& s : args) cargv.push_back(s.data());
    cargv.push_back(nullptr);
    pid_t pid = 0;
    int rc = posix_spawnp(&pid, cargv[0], &actions, nullptr, cargv.data(), envp.data());
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) {
        *why = std::strerror(rc);
        return -1;
    }
    int status = 0;
    while (waitpid(pid, &status, 0) < 0) {
        if (errno != EINTR) {
            *why = std::strerror(errno);
            return -1;
        }
    }
    if (WIFEXITED(status)) return WEXITSTATUS(status);
    *why = "killed by signal " + std::to_string(WTERMSIG(status));
    return 128 + WTERMSIG(status);
}

std::string unique_suffix() {
    static std::atomic<unsigned> counter{0};
    return std::to_string(getpid()) + "-" + std::to_string(counter++);
}

// Collects the declarations of strata_register.
struct Collector {
    StrataRegistry reg{};
    std::vector<NativeFunction> functions;
    static int declare(StrataRegistry* r, const StrataFunctionDecl* d) {
        auto* self = static_cast<Collector*>(r->self);
        if (!d || !d->name) return 1;
        NativeFunction f;
        f.name = d->name;
        f.scalar = d->scalar;
        f.scalar_row = d->scalar_row;
        f.substance = d->substance;
        f.bounds_fn = d->bounds;
        for (int i = 0; i < d->param_count; ++i) {
            NativeParam p;
            p.name = d->params[i].name ? d->params[i].name : "";
            p.type = d->params[i].type ? d->params[i].type : "";
            p.default_text = d->params[i].default_text ? d->params[i].default_text : "";
            f.params.push_back(p);
        }
        self->functions.push_back(std::move(f));
        return 0;
    }
};

std::string trim(const std::string& s) {
    std::size_t b = s.find_first_not_of(" \t\r\n"), e = s.find_last_not_of(" \t\r\n");
    return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

}  // namespace

std::string NativeModule::cache_directory(const NativeBuildOptions& options) {
    if (!options.cache_dir.empty()) return options.cache_dir;
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x == '/') return std::string(x) + "/strata";
    if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/strata";
    return (fs::temp_directory_path() / ("strata-cache-" + std::to_string(getuid()))).string();
}

namespace {
std::vector<NativeFunctionSource> point_wise(const std::vector<NativeFunctionSource>& all,
                                             std::vector<std::string>* excluded) {
    std::vector<NativeFunctionSource> out;
    for (const NativeFunctionSource& f : all) {
        if (needs_tool_api(f)) {
            if (excluded) excluded->push_back(f.name);
        } else {
            out.push_back(f);
        }
    }
    return out;
}

std::string key_for(const std::string& unit, const Compiler& c, const std::vector<std::string>& flags) {
    Hasher h;
    h.add("strata native module, ABI " + std::to_string(STRATA_ABI_VERSION));
    h.add(unit);
    h.add(std::string(script_header_text()));
    h.add(c.identity);
    h.add(join(c.argv0));
    h.add(join(flags));
    return h.hex();
}
}  // namespace

std::string NativeModule::cache_key(const std::vector<NativeFunctionSource>& functions,
                                    const NativeBuildOptions& options) {
    std::vector<NativeFunctionSource> fns = point_wise(functions, nullptr);
    Compiler c = resolve_compiler(options);
    return key_for(generate_translation_unit(fns), c, compile_flags(c, options));
}

std::shared_ptr<NativeModule> NativeModule::build(const std::vector<NativeFunctionSource>& all,
                                                  const NativeBuildOptions& options) {
    std::shared_ptr<NativeModule> m(new NativeModule());
    std::vector<NativeFunctionSource> fns = point_wise(all, &m->excluded_);
    if (fns.empty()) return m;
    auto log = [&](const std::string& s) {
        if (options.log) options.log(s);
    };

    const std::string unit = generate_translation_unit(fns);
    Compiler compiler = resolve_compiler(options);
    std::vector<std::string> flags = compile_flags(compiler, options);
    const std::string key = key_for(unit, compiler, flags);

    const std::string cache = cache_directory(options);
    Hasher header_hash;
    header_hash.add(std::string(script_header_text()));
    const std::string include_dir = cache + "/include/" + header_hash.hex().substr(0, 16);
    const std::string native_dir = cache + "/native";
    make_dirs(include_dir + "/strata");
    make_dirs(native_dir);
    write_text_if_changed(include_dir + "/strata/script.h", script_header_text());

    const std::string so = native_dir + "/" + key + ".so";
    const std::string src = native_dir + "/" + key + ".cpp";
    m->object_path_ = so;
    m->source_path_ = src;

    std::string why;
    std::error_code ec;
    if (fs::exists(so, ec)) {
        if (m->load(so, fns, &why)) {
            m->from_cache_ = true;
            log("using cached native module " + so);
            return m;
        }
        log("rebuilding the cached native module " + so + " (" + why + ")");
        fs::remove(so, ec);
    }

    write_text_if_changed(src, unit);
    const std::string tmp = so + ".tmp-" + unique_suffix();
    const std::string out_log = native_dir + "/" + key + ".log";
    std::vector<std::string> argv = compiler.argv0;
    argv.insert(argv.end(), flags.begin(), flags.end());
    argv.insert(argv.end(), {"-I", include_dir, "-o", tmp, src});
    log("compiling " + std::to_string(fns.size()) + " C++ function" + (fns.size() == 1 ? "" : "s") + ": " +
        join(argv));
    auto t0 = std::chrono::steady_clock::now();
    int rc = run_process(argv, out_log, &why);
    m->compile_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::string output = read_text(out_log);
    fs::remove(out_log, ec);
    if (rc != 0) {
        fs::remove(tmp, ec);
        if (rc < 0)
            throw RuntimeError(ErrorKind::Internal,
                               "cannot run the C++ compiler '" + compiler.display + "': " + why);
        throw NativeCompileError("the script's C++ functions did not compile (" + compiler.display + " exited with " +
                                     std::to_string(rc) + ")",
                                 output, src);
    }
    if (rename(tmp.c_str(), so.c_str()) != 0) {
        std::string e = std::strerror(errno);
        fs::remove(tmp, ec);
        throw RuntimeError(ErrorKind::Io, "cannot store the native module " + so + ": " + e);
    }
    log("compiled the native module in " + std::to_string(m->compile_seconds_).substr(0, 4) + " s: " + so);
    if (!m->load(so, fns, &why))
        throw RuntimeError(ErrorKind::Internal, "cannot load the native module " + so + ": " + why);
    return m;
}

bool NativeModule::load(const std::string& path, const std::vector<NativeFunctionSource>& expected,
                        std::string* why) {
    void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        const char* e = dlerror();
        *why = e ? e : "dlopen failed";
        return false;
    }
    auto fail = [&](const std::string& w) {
        *why = w;
        dlclose(h);
        return false;
    };
    auto* abi = static_cast<const int*>(dlsym(h, STRATA_ABI_SYMBOL));
    if (!abi) return fail("no ABI version in the module");
    if (*abi != STRATA_ABI_VERSION)
        return fail("built for ABI version " + std::to_string(*abi) + ", this strata uses " +
                    std::to_string(STRATA_ABI_VERSION));
    auto reg = reinterpret_cast<StrataRegisterFn>(dlsym(h, STRATA_REGISTER_SYMBOL));
    if (!reg) return fail("no registration function in the module");
    Collector c;
    c.reg.self = &c;
    c.reg.declare = &Collector::declare;
    if (reg(native_host(), &c.reg) != 0) return fail("the module's registration failed");
    // The module must declare exactly the functions it was built from.
    if (c.functions.size() != expected.size()) return fail("the module declares other functions");
    for (std::size_t i = 0; i < expected.size(); ++i) {
        NativeFunction& f = c.functions[i];
        const NativeFunctionSource& e = expected[i];
        NativeKind kind = native_kind(e);
        std::size_t first = first_keyed_param(kind);
        if (f.name != e.name) return fail("the module declares '" + f.name + "' where '" + e.name + "' was expected");
        std::size_t n = e.params.size() > first ? e.params.size() - first : 0;
        if (f.params.size() != n) return fail("parameters of '" + f.name + "' differ");
        for (std::size_t k = 0; k < n; ++k) {
            const NativeParam& ep = e.params[first + k];
            if (f.params[k].name != ep.name || f.params[k].default_text != trim(ep.default_text))
                return fail("parameters of '" + f.name + "' differ");
            f.params[k] = ep;
        }
        if ((kind == NativeKind::Scalar && (!f.scalar || !f.scalar_row)) ||
            (kind == NativeKind::Substance && !f.substance) || (kind == NativeKind::Bounds && !f.bounds_fn))
            return fail("entry points of '" + f.name + "' are missing");
        f.kind = kind;
        f.file = e.file;
        f.line = e.line;
        f.column = e.column;
        f.module = this;
    }
    handle_ = h;
    functions_ = std::move(c.functions);
    by_name_.clear();
    for (std::size_t i = 0; i < functions_.size(); ++i) by_name_[functions_[i].name] = i;
    for (NativeFunction& f : functions_) {
        if (f.kind != NativeKind::Scalar) continue;
        auto it = by_name_.find(f.name + "_bounds");
        if (it != by_name_.end() && functions_[it->second].kind == NativeKind::Bounds) f.bounds = &functions_[it->second];
    }
    return true;
}

NativeModule::~NativeModule() {
    if (handle_) dlclose(handle_);
}

const NativeFunction* NativeModule::find(const std::string& name) const {
    auto it = by_name_.find(name);
    return it == by_name_.end() ? nullptr : &functions_[it->second];
}

}  // namespace strata
