// The `strata` command line (see cli.h). Options are parsed by hand: each
// subcommand declares the options it takes, so an unknown one gets a
// did-you-mean among exactly those.
#include "lang/cli/cli.h"

#include <tbb/global_control.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "lang/builtins.h"
#include "lang/cli/bind_support.h"
#include "lang/cli/realize.h"
#include "lang/evaluator.h"
#include "lang/parser.h"
#include "lang/paths.h"
#include "lang/reference_doc.h"
#include "runtime/model_info.h"
#include "runtime/model_io.h"

namespace strata::cli {
namespace {
namespace fs = std::filesystem;
using lang::DiagnosticEngine;
using lang::DiagnosticFormat;

// A usage error: reported as "strata: error: ..." with a pointer to --help.
struct UsageError {
    std::string message;
    std::string note;  // e.g. "did you mean '--resolution'?"
};

const char* kMainHelp =
    "usage: strata <command> [options]\n"
    "\n"
    "Builds layered, multi-material tetrahedral models from .vol scripts\n"
    "(Cutler et al., \"A Procedural Approach to Authoring Solid Models\", 2002).\n"
    "\n"
    "commands:\n"
    "  check FILE...        parse and check scripts without building anything\n"
    "  run FILE...          evaluate scripts, build the model, run operations, write outputs\n"
    "  doc [NAME]           describe the built-ins (--markdown: the whole reference)\n"
    "  fmt FILE...          rewrite scripts in canonical form (--check: only test)\n"
    "  info MODEL           counts, volumes, conformity and quality of a saved model\n"
    "\n"
    "options:\n"
    "  -h, --help           this help ('strata <command> --help' for a command)\n"
    "  --version            print the version\n"
    "\n"
    "exit codes: 0 ok, 64 usage, 65 script error, 66 missing input, 70 internal error,\n"
    "73 cannot create output, 74 I/O error\n";

const char* kCheckHelp =
    "usage: strata check FILE... [-D NAME=VALUE]... [-I DIR]... [--diagnostics=text|json] [-q]\n"
    "\n"
    "Parses and evaluates the scripts (in order, in one environment) and reports\n"
    "every error; builds nothing.\n"
    "\n"
    "  -D NAME=VALUE        replace the script's assignment of NAME by VALUE (a literal or a name)\n"
    "  -I DIR               look for files named by the scripts in DIR too (after the script's\n"
    "                       own directory; STRATA_PATH entries are searched after -I)\n"
    "  --diagnostics=FORMAT text (default) or json\n"
    "  -q, --quiet          report errors only (no warnings or notes)\n";

const char* kRunHelp =
    "usage: strata run FILE... [-o OUT]... [-D NAME=VALUE]... [-I DIR]... [--resolution N]\n"
    "                  [--threads N] [--max-memory SIZE] [--surfaces DIR] [--dump-field NAME]\n"
    "                  [--no-native] [--improve] [--no-repair] [--no-fit]\n"
    "                  [--lattice bcc|five|bisection|octree]\n"
    "                  [--tets N] [--mesher lattice|adaptive|tetgen]\n"
    "                  [-q|-v] [--diagnostics=text|json]\n"
    "\n"
    "Evaluates the scripts, builds the volumetric model, applies the operations\n"
    "in order and writes the outputs.\n"
    "\n"
    "  -o OUT               output file (format from the extension); NAME=FILE writes the\n"
    "                       value named NAME\n"
    "  -D NAME=VALUE        replace the script's assignment of NAME by VALUE\n"
    "  -I DIR               look for files named by the scripts in DIR too\n"
    "  --resolution N       grid cells along the longest side of the model, unless a volume\n"
    "                       sets its own (which wins, with a warning)\n"
    "  --threads N          worker threads (default: all cores); results do not depend on it\n"
    "  --max-memory SIZE    memory budget, e.g. 512M, 8G (default 8G)\n"
    "  --surfaces DIR       also write the layer interfaces as meshes into DIR\n"
    "  --dump-field NAME    write the sampled distance field of NAME\n"
    "  --no-native          do not compile the script's C++ functions\n"
    "  --improve            improve the tets' shape after meshing (flips, collapses, smoothing)\n"
    "  --no-repair          keep the tets as cut: by default the tets under 12 or over\n"
    "                       162 degrees are repaired (local flips, collapses, smoothing;\n"
    "                       also after --improve and --tets), and every model not kept as\n"
    "                       cut has its vertices on no interface smoothed (also after TetGen)\n"
    "  --no-fit             keep every interface vertex on its level set: by default they\n"
    "                       are moved off it so that the interface's triangles cross the\n"
    "                       level set instead of cutting under it (on curved interfaces\n"
    "                       about 0.6x the distance and a tenth of the volume error)\n"
    "  --lattice KIND       background lattice: bcc (default: 12 tets a cell, better shaped)\n"
    "                       or five (five tets a cube, 2.3x fewer tets at the same resolution);\n"
    "                       with mesher = adaptive, bisection (fewest tets) or octree (rounder\n"
    "                       coarse tets); default: octree where accuracy coarsens an interface\n"
    "  --tets N             simplify to about N tets (implies --improve) unless a volume sets tets;\n"
    "                       with mesher = adaptive and no accuracy set, the lattice's accuracy\n"
    "                       is first chosen so it starts near N (faster, interfaces moved less)\n"
    "  --mesher NAME        lattice (default), adaptive or tetgen, unless a volume sets mesher\n"
    "  -q, --quiet          errors only; -v, --verbose: progress and timings\n"
    "  --diagnostics=FORMAT text (default) or json\n";

const char* kDocHelp =
    "usage: strata doc [NAME] [--markdown]\n"
    "\n"
    "Without NAME, lists every built-in; with NAME, describes its parameters.\n"
    "  --markdown           print the whole reference (docs/reference.md)\n";

const char* kFmtHelp =
    "usage: strata fmt FILE... [--check] [--stdout]\n"
    "\n"
    "Rewrites each FILE in canonical form, keeping its comments.\n"
    "  --check              change nothing; exit 1 if a file is not in canonical form\n"
    "  --stdout             print the formatted text instead of rewriting the file\n";

const char* kInfoHelp =
    "usage: strata info MODEL [--json]\n"
    "\n"
    "Reads a saved model (.vtu) and reports tets and vertices per material, volume per\n"
    "material, the bounding box, the conformity check, dihedral angles, the tets under 12\n"
    "or over 162 degrees, radius ratios and the paper's quality score (section 4.4).\n"
    "  --json               the same as one JSON object\n";

// --- option scanning ---------------------------------------------------------
struct OptionSpec {
    std::string name;   // "--resolution", "-o"
    std::string alias;  // "-q" for "--quiet"
    bool takes_value = false;
};

struct ParsedArgs {
    std::vector<std::string> positional;
    std::vector<std::pair<std::string, std::string>> options;  // canonical name, value
    bool has(const std::string& n) const {
        for (auto& [k, v] : options)
            if (k == n) return true;
        return false;
    }
    std::vector<std::string> all(const std::string& n) const {
        std::vector<std::string> out;
        for (auto& [k, v] : options)
            if (k == n) out.push_back(v);
        return out;
    }
    std::optional<std::string> last(const std::string& n) const {
        std::optional<std::string> r;
        for (auto& [k, v] : options)
            if (k == n) r = v;
        return r;
    }
};

ParsedArgs scan(const std::vector<std::string>& args, const std::vector<OptionSpec>& specs) {
    ParsedArgs out;
    std::vector<std::string> names;
    for (auto& s : specs) {
        names.push_back(s.name);
        if (!s.alias.empty()) names.push_back(s.alias);
    }
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        if (a == "--") {
            for (++i; i < args.size(); ++i) out.positional.push_back(args[i]);
            break;
        }
        if (a.size() < 2 || a[0] != '-') {
            out.positional.push_back(a);
            continue;
        }
        const OptionSpec* spec = nullptr;
        std::optional<std::string> value;
        for (auto& s : specs) {
            for (const std::string& n : {s.name, s.alias}) {
                if (n.empty()) continue;
                if (a == n) spec = &s;
                else if (s.takes_value && n.rfind("--", 0) == 0 && a.rfind(n + "=", 0) == 0)
                    spec = &s, value = a.substr(n.size() + 1);
                else if (s.takes_value && n.size() == 2 && a.rfind(n, 0) == 0 && a.size() > 2 && a[1] != '-')
                    spec = &s, value = a.substr(2);  // -DNAME=VALUE, -IDIR, -oFILE
                if (spec) break;
            }
            if (spec) break;
        }
        if (!spec) {
            std::string word = a.substr(0, a.find('='));
            std::string m = lang::closest_match(word, names);
            throw UsageError{"unknown option '" + word + "'", m.empty() ? "" : "did you mean '" + m + "'?"};
        }
        if (spec->takes_value && !value) {
            if (i + 1 >= args.size()) throw UsageError{"option '" + a + "' needs a value", ""};
            value = args[++i];
        }
        if (!spec->takes_value && value) throw UsageError{"option '" + spec->name + "' takes no value", ""};
        out.options.emplace_back(spec->name, value.value_or(""));
    }
    return out;
}

int parse_count(const std::string& option, const std::string& text, int min) {
    char* end = nullptr;
    errno = 0;
    long v = std::strtol(text.c_str(), &end, 10);
    if (text.empty() || *end || errno || v < min || v > 1000000000)
        throw UsageError{"invalid value '" + text + "' for " + option + ": expected an integer >= " + std::to_string(min),
                         ""};
    return static_cast<int>(v);
}

// "8G", "512M", "1.5GiB", "1000000": binary multiples.
std::size_t parse_size(const std::string& text) {
    char* end = nullptr;
    errno = 0;
    double v = std::strtod(text.c_str(), &end);
    std::string unit = end ? std::string(end) : "";
    for (auto& c : unit) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    double mult = 0;
    if (unit == "" || unit == "B") mult = 1;
    else if (unit == "K" || unit == "KB" || unit == "KIB") mult = 1024.0;
    else if (unit == "M" || unit == "MB" || unit == "MIB") mult = 1024.0 * 1024;
    else if (unit == "G" || unit == "GB" || unit == "GIB") mult = 1024.0 * 1024 * 1024;
    else if (unit == "T" || unit == "TB" || unit == "TIB") mult = 1024.0 * 1024 * 1024 * 1024;
    if (text.empty() || end == text.c_str() || errno || mult == 0 || !(v > 0) || !std::isfinite(v * mult) ||
        v * mult > 1e18)
        throw UsageError{"invalid size '" + text + "' for --max-memory: expected e.g. 512M or 8G", ""};
    return static_cast<std::size_t>(v * mult);
}

DiagnosticFormat diagnostics_format(const ParsedArgs& a) {
    auto f = a.last("--diagnostics");
    if (!f || *f == "text") return DiagnosticFormat::Text;
    if (*f == "json") return DiagnosticFormat::Json;
    throw UsageError{"invalid value '" + *f + "' for --diagnostics: expected text or json", ""};
}

// --- diagnostics output -------------------------------------------------------
class Reporter {
public:
    Reporter(std::ostream& err, DiagnosticFormat format, bool errors_only)
        : err_(err), format_(format), errors_only_(errors_only) {}
    // Text is shown at the end of each phase (so errors appear before a long
    // build); JSON is one array, at the very end.
    void phase_done(DiagnosticEngine& diags) {
        if (format_ == DiagnosticFormat::Json) return;
        emit(diags, DiagnosticFormat::Text);
        diags.clear();
    }
    void finish(DiagnosticEngine& diags) { emit(diags, format_); }

private:
    void emit(const DiagnosticEngine& diags, DiagnosticFormat f) {
        if (!errors_only_) {
            if (f == DiagnosticFormat::Json || !diags.diagnostics().empty()) diags.render(err_, f);
            return;
        }
        DiagnosticEngine only;
        for (auto& d : diags.diagnostics())
            if (d.severity == lang::Severity::Error) only.report(d.severity, d.range, d.message).notes = d.notes;
        if (f == DiagnosticFormat::Json || !only.diagnostics().empty()) only.render(err_, f);
    }
    std::ostream& err_;
    DiagnosticFormat format_;
    bool errors_only_;
};

// --- loading scripts ----------------------------------------------------------
struct Loaded {
    std::vector<std::unique_ptr<lang::SourceFile>> files;
    std::vector<lang::Script> scripts;
};

// Reads every FILE; returns 0 or the exit code of the first failure (66 / 74).
int read_inputs(const std::vector<std::string>& paths, Loaded& loaded, DiagnosticEngine& diags) {
    for (const std::string& p : paths) {
        std::error_code ec;
        auto st = fs::status(p, ec);
        if (ec || !fs::exists(st)) {
            diags.error({}, "cannot open '" + p + "': No such file or directory");
            return kNoInput;
        }
        if (fs::is_directory(st)) {
            diags.error({}, "cannot read '" + p + "': it is a directory");
            return kNoInput;
        }
        std::ifstream in(p, std::ios::binary);
        if (!in) {
            diags.error({}, "cannot open '" + p + "': " + std::strerror(errno));
            return kNoInput;
        }
        std::stringstream ss;
        ss << in.rdbuf();
        if (in.bad()) {
            diags.error({}, "error reading '" + p + "'");
            return kIOError;
        }
        loaded.files.push_back(std::make_unique<lang::SourceFile>(p, ss.str()));
    }
    loaded.scripts.reserve(loaded.files.size());
    for (auto& f : loaded.files) loaded.scripts.push_back(lang::parse_script(*f, diags));
    return kOk;
}

// Shared by check and run: -D / -I into EvalOptions. Returns false on a bad -D.
bool eval_options(const ParsedArgs& a, lang::EvalOptions& options, DiagnosticEngine& diags) {
    bool ok = true;
    for (const std::string& d : a.all("-D")) {
        lang::Define def;
        if (lang::parse_define(d, def, diags))
            options.defines.push_back(std::move(def));
        else
            ok = false;
    }
    options.search_dirs = lang::search_path(a.all("-I"));
    return ok;
}

// --- subcommands ----------------------------------------------------------------
int cmd_check(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
    ParsedArgs a = scan(args, {{"-D", "", true}, {"-I", "", true}, {"--diagnostics", "", true},
                              {"--quiet", "-q", false}, {"--help", "-h", false}});
    if (a.has("--help")) {
        out << kCheckHelp;
        return kOk;
    }
    if (a.positional.empty()) throw UsageError{"check: no input files", ""};
    Reporter reporter(err, diagnostics_format(a), a.has("--quiet"));
    DiagnosticEngine diags;
    lang::EvalOptions options;
    if (!eval_options(a, options, diags)) {
        reporter.finish(diags);
        return kUsage;
    }
    Loaded loaded;
    int code = read_inputs(a.positional, loaded, diags);
    if (code == kOk && !diags.has_errors()) {
        std::vector<const lang::Script*> ptrs;
        for (auto& s : loaded.scripts) ptrs.push_back(&s);
        lang::evaluate(ptrs, options, diags);
    }
    if (code == kOk && diags.has_errors()) code = kDataError;
    reporter.finish(diags);
    return code;
}

// Output paths must be creatable before hours of work, not after.
bool check_output(const std::string& spec, DiagnosticEngine& diags) {
    std::string file = spec;
    std::size_t eq = spec.find('=');
    if (eq != std::string::npos && eq > 0 &&
        spec.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_") == eq)
        file = spec.substr(eq + 1);
    if (file.empty()) {
        diags.error({}, "-o " + spec + ": no file name");
        return false;
    }
    fs::path dir = fs::path(file).parent_path();
    if (dir.empty()) dir = ".";
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
        diags.error({}, "cannot create '" + file + "': directory '" + dir.string() + "' does not exist");
        return false;
    }
    if (fs::is_directory(file, ec)) {
        diags.error({}, "cannot create '" + file + "': it is a directory");
        return false;
    }
    if (access(dir.c_str(), W_OK) != 0) {
        diags.error({}, "cannot create '" + file + "': directory '" + dir.string() + "' is not writable");
        return false;
    }
    return true;
}

int cmd_run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
    ParsedArgs a = scan(args, {{"-o", "", true},
                              {"-D", "", true},
                              {"-I", "", true},
                              {"--resolution", "", true},
                              {"--threads", "", true},
                              {"--max-memory", "", true},
                              {"--surfaces", "", true},
                              {"--dump-field", "", true},
                              {"--no-native", "", false},
                              {"--tets", "", true},
                              {"--mesher", "", true},
                              {"--improve", "", false},
                              {"--repair", "", false},
                              {"--no-repair", "", false},
                              {"--no-fit", "", false},
                              {"--lattice", "", true},
                              {"--quiet", "-q", false},
                              {"--verbose", "-v", false},
                              {"--diagnostics", "", true},
                              {"--help", "-h", false}});
    if (a.has("--help")) {
        out << kRunHelp;
        return kOk;
    }
    if (a.positional.empty()) throw UsageError{"run: no input files", ""};
    if (a.has("--quiet") && a.has("--verbose")) throw UsageError{"-q and -v cannot be used together", ""};
    RunOptions run;
    run.outputs = a.all("-o");
    run.surfaces_dirs = a.all("--surfaces");
    run.dump_fields = a.all("--dump-field");
    if (auto r = a.last("--resolution")) run.resolution = parse_count("--resolution", *r, 1);
    if (auto t = a.last("--threads")) run.threads = parse_count("--threads", *t, 1);
    if (auto m = a.last("--max-memory")) run.max_memory = parse_size(*m);
    run.verbosity = a.has("--quiet") ? 0 : a.has("--verbose") ? 2 : 1;
    run.native = !a.has("--no-native");
    if (auto t = a.last("--tets")) run.tets = parse_count("--tets", *t, 1);
    run.improve = a.has("--improve");
    if (a.has("--repair") && a.has("--no-repair")) throw UsageError{"--repair and --no-repair cannot be used together", ""};
    run.repair = !a.has("--no-repair");  // --repair: the default, said explicitly
    run.fit_interfaces = !a.has("--no-fit");
    if (auto l = a.last("--lattice")) {
        const std::vector<std::string> kinds = {"bcc", "five", "bisection", "octree"};
        if (std::find(kinds.begin(), kinds.end(), *l) == kinds.end()) {
            std::string close = lang::closest_match(*l, kinds);
            throw UsageError{"--lattice: unknown lattice '" + *l + "'; use bcc, five, bisection or octree",
                             close.empty() ? "" : "did you mean '" + close + "'?"};
        }
        run.lattice = *l;
    }
    if (auto m = a.last("--mesher")) {
        if (*m != "lattice" && *m != "adaptive" && *m != "tetgen") {
            std::string close = lang::closest_match(*m, {"lattice", "adaptive", "tetgen"});
            throw UsageError{"--mesher: unknown mesher '" + *m + "'; use lattice, adaptive or tetgen",
                             close.empty() ? "" : "did you mean '" + close + "'?"};
        }
        run.mesher = *m;
    }
    Reporter reporter(err, diagnostics_format(a), a.has("--quiet"));

    DiagnosticEngine diags;
    lang::EvalOptions options;
    if (!eval_options(a, options, diags)) {
        reporter.finish(diags);
        return kUsage;
    }
    Loaded loaded;
    int code = read_inputs(a.positional, loaded, diags);
    if (code != kOk || diags.has_errors()) {
        reporter.finish(diags);
        return code != kOk ? code : kDataError;
    }
    std::vector<const lang::Script*> ptrs;
    for (auto& s : loaded.scripts) ptrs.push_back(&s);
    lang::Program program = lang::evaluate(ptrs, options, diags);
    if (diags.has_errors()) {
        reporter.finish(diags);
        return kDataError;
    }
    for (auto& o : run.outputs)
        if (!check_output(o, diags)) {
            reporter.finish(diags);
            return kCannotCreate;
        }
    reporter.phase_done(diags);

    // The thread count is a process-wide TBB setting, held for the whole run.
    std::unique_ptr<tbb::global_control> threads;
    if (run.threads > 0)
        threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                        static_cast<std::size_t>(run.threads));
    code = realize_and_run(program, run, diags);
    if (code == kOk && diags.has_errors()) code = kInternal;  // never 0 after an error
    if (code != kOk && !diags.has_errors()) diags.error({}, "the run failed (exit code " + std::to_string(code) + ")");
    reporter.finish(diags);
    return code;
}

int cmd_doc(const std::vector<std::string>& args, std::ostream& out, std::ostream&) {
    ParsedArgs a = scan(args, {{"--markdown", "", false}, {"--help", "-h", false}});
    if (a.has("--help")) {
        out << kDocHelp;
        return kOk;
    }
    if (a.positional.size() > 1) throw UsageError{"doc: give at most one NAME", ""};
    if (a.has("--markdown")) {
        if (!a.positional.empty()) throw UsageError{"doc: --markdown prints everything; give no NAME", ""};
        out << lang::reference_markdown();
        return kOk;
    }
    if (a.positional.empty()) {
        out << lang::builtin_list_text();
        return kOk;
    }
    const std::string& name = a.positional[0];
    bool found = false;
    for (const lang::BuiltinSpec& b : lang::builtins())
        if (b.name == name) {
            out << (found ? "\n" : "") << lang::builtin_text(b);
            found = true;
        }
    if (!found) {
        std::vector<std::string> names;
        for (auto& b : lang::builtins()) names.push_back(b.name);
        std::string m = lang::closest_match(name, names);
        throw UsageError{"doc: unknown built-in '" + name + "'", m.empty() ? "" : "did you mean '" + m + "'?"};
    }
    return kOk;
}

int cmd_fmt(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
    ParsedArgs a = scan(args, {{"--check", "", false}, {"--stdout", "", false}, {"--help", "-h", false}});
    if (a.has("--help")) {
        out << kFmtHelp;
        return kOk;
    }
    if (a.positional.empty()) throw UsageError{"fmt: no input files", ""};
    if (a.has("--check") && a.has("--stdout")) throw UsageError{"fmt: --check and --stdout cannot be used together", ""};
    int result = kOk;
    for (const std::string& path : a.positional) {
        DiagnosticEngine diags;
        Loaded loaded;
        int code = read_inputs({path}, loaded, diags);
        if (code == kOk && diags.has_errors()) code = kDataError;
        if (code != kOk) {
            diags.render(err);
            return code;
        }
        const std::string& original = loaded.files[0]->text();
        std::string formatted = lang::format_script(loaded.scripts[0]);
        // The formatter must never change meaning: re-parse and compare.
        lang::SourceFile again(path, formatted);
        DiagnosticEngine again_diags;
        lang::Script reparsed = lang::parse_script(again, again_diags);
        if (again_diags.has_errors() || !lang::same_structure(loaded.scripts[0], reparsed)) {
            err << "strata: error: internal error: formatting '" << path
                << "' would change its meaning; the file is left unchanged\n";
            return kInternal;
        }
        if (a.has("--check")) {
            if (formatted != original) result = kNotCanonical;
            continue;
        }
        if (a.has("--stdout")) {
            out << formatted;
            continue;
        }
        if (formatted == original) continue;
        // Write beside the file, then rename: a failure never leaves half a script.
        std::string tmp = path + ".strata-fmt.tmp";
        {
            std::ofstream o(tmp, std::ios::binary | std::ios::trunc);
            if (!o) {
                err << "strata: error: cannot create '" << tmp << "': " << std::strerror(errno) << "\n";
                return kCannotCreate;
            }
            o << formatted;
            o.flush();
            if (!o) {
                err << "strata: error: error writing '" << tmp << "'\n";
                std::error_code ec;
                fs::remove(tmp, ec);
                return kIOError;
            }
        }
        std::error_code ec;
        fs::permissions(tmp, fs::status(path, ec).permissions(), ec);
        fs::rename(tmp, path, ec);
        if (ec) {
            err << "strata: error: cannot replace '" << path << "': " << ec.message() << "\n";
            fs::remove(tmp, ec);
            return kIOError;
        }
    }
    return result;
}

int cmd_info(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
    ParsedArgs a = scan(args, {{"--json", "", false}, {"--help", "-h", false}});
    if (a.has("--help")) {
        out << kInfoHelp;
        return kOk;
    }
    if (a.positional.size() != 1) throw UsageError{"info: give exactly one MODEL file", ""};
    const std::string& path = a.positional[0];
    if (!fs::exists(path)) {
        err << "strata: error: " << path << ": no such file\n";
        return kNoInput;
    }
    try {
        TetModel model = read_model(path);
        out << (a.has("--json") ? model_info_json(model) : model_info_text(model));
        return kOk;
    } catch (const RuntimeError& e) {
        err << "strata: error: " << e.what() << "\n";
        return exit_code_for_kind(e.kind());
    }
}

}  // namespace

int run_command_line(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
    std::vector<std::string> args(argv + 1, argv + argc);
    const std::vector<std::string> commands = {"check", "run", "doc", "fmt", "info"};
    std::string command = args.empty() ? "" : args[0];
    try {
        if (command.empty()) throw UsageError{"no command given", ""};
        if (command == "--help" || command == "-h" || command == "help") {
            out << kMainHelp;
            return kOk;
        }
        if (command == "--version") {
            out << "strata " << STRATA_VERSION << "\n";
            return kOk;
        }
        std::vector<std::string> rest(args.begin() + 1, args.end());
        if (command == "check") return cmd_check(rest, out, err);
        if (command == "run") return cmd_run(rest, out, err);
        if (command == "doc") return cmd_doc(rest, out, err);
        if (command == "fmt") return cmd_fmt(rest, out, err);
        if (command == "info") return cmd_info(rest, out, err);
        std::string m = lang::closest_match(command, command[0] == '-' ? std::vector<std::string>{"--help", "--version"}
                                                                       : commands);
        throw UsageError{(command[0] == '-' ? "unknown option '" : "unknown command '") + command + "'",
                         m.empty() ? "" : "did you mean '" + m + "'?"};
    } catch (const UsageError& u) {
        err << "strata: error: " << u.message << "\n";
        if (!u.note.empty()) err << "strata: note: " << u.note << "\n";
        bool sub = std::find(commands.begin(), commands.end(), command) != commands.end();
        err << "Try 'strata " << (sub ? command + " " : std::string()) << "--help'.\n";
        return kUsage;
    }
}

}  // namespace strata::cli
