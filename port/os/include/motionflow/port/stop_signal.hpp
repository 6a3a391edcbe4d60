// Stopping a long-running tool or the controller cleanly on SIGINT / SIGTERM (POSIX).
//
// install_stop_signals() makes both signals set one process-wide flag (async-signal-safe: a
// sig_atomic_t) instead of terminating; the loops poll stop_requested() and finish their work
// (flush, summary, exit code). Cost: install is two sigaction calls (once, at start);
// stop_requested() is one volatile load; no allocation.
#pragma once

namespace mf::port {

/// SIGINT and SIGTERM set the stop flag from now on. False when sigaction failed.
bool install_stop_signals() noexcept;
/// True once SIGINT or SIGTERM arrived after install_stop_signals().
bool stop_requested() noexcept;

}  // namespace mf::port
