// Per-thread scratch buffers that are never destroyed. A `thread_local` object with a destructor makes glibc
// register that destructor when a thread first uses it, and when memory is exhausted the registration aborts the
// process ("failed to register TLS destructor", exit 134, seen under a memory limit in
// Cli.ABackendThatRunsOutOfMemoryEndsInOneLineNamingItNeverASignal). A thread_local pointer needs no
// registration, and the `new` behind it throws std::bad_alloc, which the backends report as out of memory. The
// buffer lives as long as its thread (the worker pools keep theirs for the process).
#pragma once

namespace vantage {

// The calling thread's buffer of type T for the use named by Tag (a distinct type per use, so that two buffers of
// one type do not share storage).
template <class Tag, class T>
T& thread_scratch() {
  thread_local T* scratch = nullptr;
  if (!scratch) scratch = new T();
  return *scratch;
}

}  // namespace vantage
