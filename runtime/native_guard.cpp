#include "runtime/native_guard.h"

#include <setjmp.h>
#include <signal.h>

#include <atomic>
#include <cstdlib>
#include <mutex>

namespace strata {
namespace {

constexpr int kSignals[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT};
struct sigaction g_previous[NSIG];

thread_local sigjmp_buf* t_jump = nullptr;
thread_local volatile sig_atomic_t t_signal = 0;

void on_fault(int sig, siginfo_t* info, void*) {
    if (sigjmp_buf* jump = t_jump) {
        t_jump = nullptr;
        t_signal = sig;
        siglongjmp(*jump, 1);
    }
    // Not a guarded call: give the signal to whoever had it before. Returning
    // re-runs a faulting instruction under the restored disposition; a signal
    // that was sent (raise, kill) has to be sent again.
    sigaction(sig, &g_previous[sig], nullptr);
    if (info == nullptr || info->si_code <= 0) raise(sig);
}

std::atomic<bool> g_installed{false};

void install_handler() {
    static std::once_flag once;
    std::call_once(once, [] {
        struct sigaction sa = {};
        sa.sa_sigaction = on_fault;
        sa.sa_flags = SA_SIGINFO | SA_ONSTACK | SA_NODEFER;
        sigemptyset(&sa.sa_mask);
        for (int s : kSignals) sigaction(s, &sa, &g_previous[s]);
        g_installed.store(true, std::memory_order_release);
    });
}

// An alternate signal stack for this thread, so a fault caused by a stack
// overflow still has a stack to run the handler on.
class AltStack {
public:
    AltStack() {
        stack_t ss = {};
        stack_t old = {};
        if (sigaltstack(nullptr, &old) == 0 && !(old.ss_flags & SS_DISABLE)) return;  // one is already set
        memory_ = std::malloc(kSize);
        if (!memory_) return;
        ss.ss_sp = memory_;
        ss.ss_size = kSize;
        ss.ss_flags = 0;
        if (sigaltstack(&ss, nullptr) != 0) {
            std::free(memory_);
            memory_ = nullptr;
        }
    }
    ~AltStack() {
        if (!memory_) return;
        stack_t ss = {};
        ss.ss_flags = SS_DISABLE;
        sigaltstack(&ss, nullptr);
        std::free(memory_);
    }
    AltStack(const AltStack&) = delete;
    AltStack& operator=(const AltStack&) = delete;

private:
    static constexpr std::size_t kSize = 64 * 1024;
    void* memory_ = nullptr;
};

// The hot path reads only this trivially initialised flag; the AltStack
// object (with its destructor) is created once per thread.
thread_local bool t_has_alt_stack = false;

void make_alt_stack() {
    thread_local AltStack alt;
    (void)alt;
    t_has_alt_stack = true;
}

}  // namespace

int run_guarded(void (*fn)(void*), void* data) {
    if (!g_installed.load(std::memory_order_acquire)) install_handler();
    if (!t_has_alt_stack) make_alt_stack();
    sigjmp_buf jump;
    sigjmp_buf* volatile outer = t_jump;  // guards may nest (a guarded call calling back)
    if (sigsetjmp(jump, 0) != 0) {
        t_jump = outer;
        return t_signal;
    }
    t_jump = &jump;
    fn(data);
    t_jump = outer;
    return 0;
}

const char* fault_description(int signal) {
    switch (signal) {
    case SIGSEGV: return "segmentation fault (SIGSEGV)";
    case SIGBUS: return "bus error (SIGBUS)";
    case SIGFPE: return "arithmetic exception, e.g. integer division by zero (SIGFPE)";
    case SIGILL: return "illegal instruction (SIGILL)";
    case SIGABRT: return "abort (SIGABRT)";
    }
    return "a fatal signal";
}

}  // namespace strata
