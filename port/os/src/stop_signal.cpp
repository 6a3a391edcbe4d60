#include "motionflow/port/stop_signal.hpp"

#include <signal.h>

#include <csignal>
#include <cstring>

namespace mf::port {

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_stop_signal(int) { g_stop = 1; }
}  // namespace

bool install_stop_signals() noexcept {
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  return sigaction(SIGINT, &sa, nullptr) == 0 && sigaction(SIGTERM, &sa, nullptr) == 0;
}

bool stop_requested() noexcept { return g_stop != 0; }

}  // namespace mf::port
