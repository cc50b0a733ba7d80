#pragma once
// Hand-over of the latest value between two threads, by value, without locks: a triple buffer.
// The writer fills its back slot and swaps it with the middle one; the reader swaps the middle
// one into its front slot when a fresh value is flagged. Neither ever waits for the other, and
// the reader always sees a complete value (never a torn one). One writer thread, one reader.
#include <atomic>
#include <cstdint>

namespace cabsim {

template <class T>
class LatestMailbox {
public:
  void publish(const T& value) {
    slots_[back_] = value;
    const std::uint8_t previous = middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = previous & kIndex;
  }

  // Takes the newest value if one arrived since the last take; returns false otherwise.
  bool take(T& out) {
    if ((middle_.load(std::memory_order_acquire) & kFresh) == 0) return false;
    const std::uint8_t previous = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = previous & kIndex;
    out = slots_[front_];
    return true;
  }

private:
  static constexpr std::uint8_t kIndex = 0x3;
  static constexpr std::uint8_t kFresh = 0x4;
  T slots_[3]{};
  std::uint8_t back_ = 0;                 // writer's own
  std::atomic<std::uint8_t> middle_{1};   // shared: index | fresh flag
  std::uint8_t front_ = 2;                // reader's own
};

}  // namespace cabsim
