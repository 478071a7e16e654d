// A guard around calls into code compiled from a script: a synchronous fault
// inside it (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, stack overflow) makes
// the call return the signal number instead of killing the process, so the
// run can stop with a message naming the script function.
//
// How: a process-wide handler (installed once, chaining to whatever was there
// before) siglongjmps to the guard active on the faulting thread; threads
// without an active guard get the previous disposition. Each thread running
// guarded calls gets an alternate signal stack so a stack overflow can be
// caught too. The jump buffer does not save the signal mask (a syscall per
// call would dominate small functions); the handler runs with SA_NODEFER so
// no signal stays blocked after the jump.
//
// After a fault the abandoned frames are not unwound: the caller must treat
// the module as unusable (the run stops), not retry.
#pragma once

namespace strata {

// Runs fn(data) on this thread. Returns 0, or the signal that interrupted it.
int run_guarded(void (*fn)(void*), void* data);

// "segmentation fault (SIGSEGV)" and so on.
const char* fault_description(int signal);

}  // namespace strata
