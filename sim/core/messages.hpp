#pragma once
// Typed messages in a deferred queue (Delta3D's game-manager queue, without string dispatch).
//
// Delivery order, fixed and documented:
//   1. Messages are delivered in the order they were posted, whatever their type.
//   2. Each message goes to its type's subscribers in the order they subscribed.
//   3. A message posted while messages are being delivered waits for the next delivery: one tick
//      later. (Delta3D drains until empty; that lets two components ping-pong forever within one
//      tick, and makes the delivery time of a message depend on who else is listening.)
//
// Each message type has its own channel holding its pending values in a vector, so steady-state
// posting allocates nothing; the queue keeps only (channel, index) pairs for the global order.
// The type's channel number comes from a per-type static counter, never from a name.
#include <cstdint>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

namespace cabsim {

namespace detail {
inline std::uint32_t next_message_type_id() {
  static std::uint32_t counter = 0;
  return counter++;
}
template <class T>
std::uint32_t message_type_id() {
  static const std::uint32_t id = next_message_type_id();
  return id;
}
}  // namespace detail

class MessageQueue {
public:
  template <class T>
  void subscribe(std::function<void(const T&)> handler) {
    channel<T>().subscribers.push_back(std::move(handler));
  }

  template <class T>
  void post(T message) {
    auto& ch = channel<T>();
    order_.push_back({detail::message_type_id<T>(), static_cast<std::uint32_t>(ch.posted.size())});
    ch.posted.push_back(std::move(message));
  }

  // Delivers every message posted before this call, in posting order.
  void deliver();
  std::size_t pending() const { return order_.size(); }

private:
  struct ChannelBase {
    virtual ~ChannelBase() = default;
    virtual void begin_delivery() = 0;  // moves posted messages to the delivering batch
    virtual void deliver_one(std::uint32_t index) = 0;
    virtual void end_delivery() = 0;
  };
  template <class T>
  struct Channel final : ChannelBase {
    std::vector<T> posted;
    std::vector<T> delivering;
    std::vector<std::function<void(const T&)>> subscribers;
    void begin_delivery() override { delivering.swap(posted); }
    void deliver_one(std::uint32_t index) override {
      for (auto& s : subscribers) s(delivering[index]);
    }
    void end_delivery() override { delivering.clear(); }
  };

  template <class T>
  Channel<T>& channel() {
    const std::uint32_t id = detail::message_type_id<T>();
    if (id >= channels_.size()) channels_.resize(id + 1);
    if (!channels_[id]) channels_[id] = std::make_unique<Channel<T>>();
    return static_cast<Channel<T>&>(*channels_[id]);
  }

  std::vector<std::unique_ptr<ChannelBase>> channels_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> order_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> delivering_order_;
};

inline void MessageQueue::deliver() {
  if (order_.empty()) return;
  delivering_order_.swap(order_);
  for (auto& ch : channels_)
    if (ch) ch->begin_delivery();
  for (const auto& [channel_id, index] : delivering_order_) channels_[channel_id]->deliver_one(index);
  for (auto& ch : channels_)
    if (ch) ch->end_delivery();
  delivering_order_.clear();
}

}  // namespace cabsim
