#include "ecs/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace densus {

Progress::Progress(const Settings& s, bool quiet)
    : set_(s), quiet_(quiet), tty_(isatty(STDERR_FILENO) && !quiet), last_(clock::now()), t0_(last_) {}

void Progress::say(const std::string& m) const {
  if (!quiet_) std::fprintf(stderr, "%s\n", m.c_str());
}

void Progress::prepare_tick(const World& w) {
  // as shear_tick: in place every second on a terminal, a line every 10 s otherwise (a log file)
  if (!set_.progress || quiet_ || std::chrono::duration<double>(clock::now() - last_).count() <= (tty_ ? 1 : 10))
    return;
  last_ = clock::now();
  const std::string of = prepare_expected_ > 0 ? " of about " + std::to_string(prepare_expected_) : "";
  std::fprintf(stderr, "%sprepare step %ld%s  T_y %.1f Pa  H %.4f m%s", tty_ ? "\r" : "", long(w.step), of.c_str(),
               w.plates[1].force.y / (w.box.Lx * w.box.Lz), w.plates[1].y - w.plates[0].y, tty_ ? "   " : "\n");
}

void Progress::prepare_done(const World& w) {
  if (tty_ && set_.progress) std::fprintf(stderr, "\n");
  say("prepared in " + std::to_string(w.step) + " steps");
}

double Progress::fraction(const World& w) const {
  return set_.steps >= 0 ? double(w.step) / double(std::max<int64_t>(set_.steps, 1))
                         : w.strain / std::max(set_.strain, 1e-300);
}

void Progress::shear_start(const World& w) {
  t0_ = last_ = clock::now();
  step0_ = w.step;
  frac0_ = fraction(w);
}

void Progress::shear_tick(const World& w) {
  if (!set_.progress || quiet_ || std::chrono::duration<double>(clock::now() - last_).count() <= (tty_ ? 1 : 10))
    return;
  last_ = clock::now();
  const double el = std::chrono::duration<double>(last_ - t0_).count();
  const double rate = double(w.step - step0_) / el;
  const double frac = fraction(w);
  const double eta = frac > frac0_ ? el * (1 - frac) / (frac - frac0_) : 0;
  std::fprintf(stderr, "%sshear strain %.3f  step %ld  %.3g particle-steps/s  ETA %.0f s%s", tty_ ? "\r" : "", w.strain,
               long(w.step), rate * double(w.p.size()), eta, tty_ ? "   " : "\n");
}

void Progress::shear_done() {
  if (tty_ && set_.progress) std::fprintf(stderr, "\n");
}

}  // namespace densus

namespace densus {

Ticker::Ticker(std::string what, bool quiet)
    : what_(std::move(what)), quiet_(quiet), tty_(isatty(STDERR_FILENO) && !quiet), t0_(clock::now()) {
  if (!quiet_) thread_ = std::thread([this] { loop(); });
}

void Ticker::stage(const std::string& part) {
  const std::lock_guard<std::mutex> lock(m_);
  part_ = part;
}

void Ticker::loop() {
  std::unique_lock<std::mutex> lock(m_);
  auto last = t0_;
  while (!cv_.wait_for(lock, std::chrono::seconds(1), [this] { return stop_; })) {
    const auto now = clock::now();
    if (std::chrono::duration<double>(now - last).count() < (tty_ ? 1 : 10) - 0.05) continue;
    last = now;
    said_ = true;
    std::fprintf(stderr, "%s%s: %s, %.0f s%s", tty_ ? "\r" : "", what_.c_str(), part_.c_str(),
                 std::chrono::duration<double>(now - t0_).count(), tty_ ? "          " : "\n");
  }
}

Ticker::~Ticker() {
  if (quiet_) return;
  {
    const std::lock_guard<std::mutex> lock(m_);
    stop_ = true;
  }
  cv_.notify_one();
  thread_.join();
  const double t = std::chrono::duration<double>(clock::now() - t0_).count();
  if (said_ || t > 1) std::fprintf(stderr, "%s%s: done in %.1f s\n", tty_ && said_ ? "\n" : "", what_.c_str(), t);
}

}  // namespace densus
