#pragma once
// When the next planning period is due, given the time of the last one.

namespace topex {

// Scan stamps jitter (a sensor's rotations, a thread's wake-ups): a strict `elapsed >= period`
// falls on the next scan whenever the stamp is a hair early, so at 10 Hz a 0.5 s period becomes
// 0.5 or 0.6 s at random, and the exploration with it (cave seed 11, 300 s: 86 % coverage with
// exact stamps, 63 % with 1 ms of jitter). A tenth of the period's slack keeps each period on
// the scan nearest its due time.
inline bool planningDue(double time, double last_plan_time, double period) {
  return time - last_plan_time >= 0.9 * period;
}

}  // namespace topex
