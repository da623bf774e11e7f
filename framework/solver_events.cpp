// The event scheduler of a Simulation: output times, the components' known
// time events and sample instants (IDASetStopTime stops), root events found
// by IDA, and what follows a change of discrete state: consistent values
// again, an event iteration for roots the jump carried across zero, and an
// IDA restart. Every handler at an instant reads the state just before it.
#include <algorithm>
#include <cmath>
#include <limits>

#include "fchps/framework/settings.hpp"
#include "fchps/framework/solver_impl.hpp"

namespace fchps {

namespace {

// "'power_ctrl' (hybrid.PowerSplitLQR): " unless the message names the component already.
std::string named(const AtomicComponent& component, const std::string& what) {
  const std::string quoted = "'" + component.path() + "'";
  if (what.find(quoted) != std::string::npos) return what;
  return quoted + " (" + component.type_name() + "): " + what;
}

// A component's event handler; the failure it reports becomes the solver's,
// and its message names the component whatever the component wrote.
void handle(const AtomicComponent& component, EventContext& ctx) {
  try {
    component.on_event(ctx);
  } catch (const ComponentError& e) {
    throw SolverError(named(component, e.what()), e.time);
  } catch (const SolverError& e) {
    throw SolverError(named(component, e.what()), e.time);
  } catch (const std::exception& e) {
    throw SolverError(named(component, std::string(e.what()) + " at t = " + number_text(ctx.t) + " s"), ctx.t);
  }
}

}  // namespace

void Simulation::schedule() {
  outputs_.clear();
  if (!options_.output_times.empty()) {
    for (double t : options_.output_times)
      if (t > options_.t0 && t <= options_.t_end) outputs_.push_back(t);
    std::sort(outputs_.begin(), outputs_.end());
  } else {
    const double dt = options_.output_interval > 0 ? options_.output_interval : (options_.t_end - options_.t0) / 100;
    for (long k = 1;; ++k) {
      const double t = options_.t0 + static_cast<double>(k) * dt;
      if (t >= options_.t_end - 1e-9 * dt) break;
      outputs_.push_back(t);
    }
    outputs_.push_back(options_.t_end);
  }
  next_output_ = 0;
  steps_since_output_ = 0;
  last_output_t_ = -1e300;
  time_events_.clear();
  const auto& leaves = assembly_.leaves();
  leaf_time_events_.clear();
  for (const auto& L : leaves) {
    leaf_time_events_.push_back(L.component->time_events(options_.t0, options_.t_end));
    for (double t : leaf_time_events_.back())
      if (t >= options_.t0 && t < options_.t_end) time_events_.push_back(t);
  }
  std::sort(time_events_.begin(), time_events_.end());
  time_events_.erase(std::unique(time_events_.begin(), time_events_.end()), time_events_.end());
  next_time_event_ = 0;
  next_sample_.assign(leaves.size(), std::numeric_limits<double>::infinity());
  for (std::size_t k = 0; k < leaves.size(); ++k) {
    const double period = leaves[k].component->sample_period();
    if (period <= 0) continue;
    const double offset = leaves[k].component->sample_offset();
    const double first = std::ceil((options_.t0 - offset) / period - 1e-9);
    next_sample_[k] = offset + std::max(0.0, first) * period;
  }
}

// Root events for the functions flagged in `found` (+1 rising, -1 falling).
void Simulation::fire_roots(const std::vector<int>& found) {
  for (const auto& L : assembly_.leaves())
    for (int k = 0; k < L.component->root_count(); ++k) {
      if (!found[L.root0 + k]) continue;
      EventContext ctx(t_, EventKind::Root, k, y_.data(), yp_.data(), assembly_.discrete().data() + L.discrete0,
                       L.global.data(), &stop_reason_);
      handle(*L.component, ctx);
      ++impl_->own.events;
      for (Observer* o : observers_)
        o->event(t_, "root " + std::to_string(k) + " of '" + L.component->path() + "' (" +
                         (found[L.root0 + k] > 0 ? "rising" : "falling") + ")", y_.data());
    }
}

bool Simulation::handle_events_at(double t, bool initial) {
  const double eps = 1e-12 * std::max(1.0, std::abs(t));
  const std::vector<double> before = assembly_.discrete();
  const auto& leaves = assembly_.leaves();
  auto notify = [&](const AtomicComponent& c, const char* what) {
    for (Observer* o : observers_) o->event(t, std::string(what) + " of '" + c.path() + "'", y_.data());
  };
  bool due_time_event = false;
  while (next_time_event_ < time_events_.size() && time_events_[next_time_event_] <= t + eps) {
    ++next_time_event_;
    due_time_event = true;
  }
  if (due_time_event)
    for (std::size_t k = 0; k < leaves.size(); ++k) {
      const auto& L = leaves[k];
      const auto& mine = leaf_time_events_[k];
      if (std::none_of(mine.begin(), mine.end(), [&](double te) { return std::abs(te - t) <= eps; })) continue;
      EventContext ctx(t, EventKind::Time, 0, y_.data(), yp_.data(), assembly_.discrete().data() + L.discrete0,
                       L.global.data(), &stop_reason_);
      handle(*L.component, ctx);
      ++impl_->own.events;
      notify(*L.component, "time event");
    }
  for (std::size_t k = 0; k < leaves.size(); ++k) {
    if (!(next_sample_[k] <= t + eps)) continue;
    const auto& L = leaves[k];
    EventContext ctx(t, EventKind::Sample, 0, y_.data(), yp_.data(), assembly_.discrete().data() + L.discrete0,
                     L.global.data(), &stop_reason_);
    handle(*L.component, ctx);
    ++impl_->own.events;
    const double period = L.component->sample_period();
    const double n_samples = std::round((next_sample_[k] - L.component->sample_offset()) / period) + 1;
    next_sample_[k] = L.component->sample_offset() + n_samples * period;
  }
  if (assembly_.discrete() == before) return false;
  if (initial) return true;
  // An event that leaves every residual as it was (a held signal that now
  // ramps on from its present value) leaves the state consistent: the
  // integrator goes on without a restart, keeping its order and step. Only
  // the leaves whose discrete states changed can have changed residuals
  // and root functions (events set discrete states only), so only those
  // are evaluated, with the discrete states before and after.
  const double* y = y_.data();
  const double* yp = yp_.data();
  const auto& after = assembly_.discrete();
  bool unchanged = true;
  std::vector<double> r_before, r_after, g_before, g_after;
  for (std::size_t k = 0; k < leaves.size() && unchanged; ++k) {
    const auto& L = leaves[k];
    const std::size_t d0 = L.discrete0, d1 = k + 1 < leaves.size() ? leaves[k + 1].discrete0 : after.size();
    if (std::equal(after.begin() + d0, after.begin() + d1, before.begin() + d0)) continue;
    unchanged = L.component->continuous_events();
    if (!unchanged) break;
    r_before.resize(static_cast<std::size_t>(L.component->equation_count()));
    r_after.resize(r_before.size());
    assembly_.leaf_residual(L, t_, y, yp, before.data(), r_before.data());
    assembly_.leaf_residual(L, t_, y, yp, after.data(), r_after.data());
    for (std::size_t i = 0; i < r_after.size() && unchanged; ++i)
      unchanged = std::abs(r_after[i] - r_before[i]) <= 1e-14 * (1.0 + std::abs(r_before[i]));
    if (unchanged && L.component->root_count() > 0) {  // IDA compares root functions against their last values
      g_before.resize(static_cast<std::size_t>(L.component->root_count()));
      g_after.resize(g_before.size());
      assembly_.leaf_roots(L, t_, y, yp, before.data(), g_before.data());
      assembly_.leaf_roots(L, t_, y, yp, after.data(), g_after.data());
      unchanged = g_after == g_before;
    }
  }
  if (unchanged) return true;
  // Event iteration: the jump can carry a root function across zero (a load
  // step moving a scheduling signal past its threshold). IDA never sees
  // such a crossing, so fire it here, with the new consistent values. The
  // root functions before the events: every leaf's, with the discrete
  // states before them.
  const int nr = assembly_.root_count();
  g_before.assign(static_cast<std::size_t>(nr), 0.0);
  g_after.assign(static_cast<std::size_t>(nr), 0.0);
  for (const auto& L : leaves) assembly_.leaf_roots(L, t_, y, yp, before.data(), g_before.data() + L.root0);
  impl_->ida_before_reinit += impl_->ida_counters();
  for (int pass = 0;; ++pass) {
    consistent_start("re-initialization after an event");
    if (nr == 0 || pass == 10 || !stop_reason_.empty()) break;
    assembly_.roots(t_, y_.data(), yp_.data(), g_after.data());
    std::vector<int> crossed(nr, 0);
    bool any = false;
    for (int k = 0; k < nr; ++k)
      if ((g_before[k] > 0) != (g_after[k] > 0)) {
        crossed[k] = g_after[k] > 0 ? 1 : -1;
        any = true;
      }
    if (!any) break;
    const std::vector<double> discrete = assembly_.discrete();
    fire_roots(crossed);
    if (assembly_.discrete() == discrete) break;
    g_before = g_after;
  }
  const int flag = IDAReInit(impl_->ida, t_, impl_->y, impl_->yp);
  if (flag < 0) fail("IDAReInit failed", flag);
  impl_->pivot_again = true;
  add_dense_outputs(t_);
  ++impl_->own.reinits;
  return true;
}

void Simulation::reinitialize() {
  Impl& im = *impl_;
  im.ida_before_reinit += im.ida_counters();
  consistent_start("re-initialization after an event");
  const int flag = IDAReInit(im.ida, t_, im.y, im.yp);
  if (flag < 0) fail("IDAReInit failed", flag);
  im.pivot_again = true;
  add_dense_outputs(t_);
  ++im.own.reinits;
}

}  // namespace fchps
