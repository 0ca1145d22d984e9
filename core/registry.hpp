// Named entries looked up by name, as in Bullet's example browser (name, description, factory).
// Tasks, methods and thresholds are each one Registry, so a typo gets the same message everywhere:
// "unknown <what> 'x'; did you mean 'y'? (known: a, b, c)".
#pragma once

#include <deque>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.hpp"
#include "core/provenance.hpp"

namespace dspbench {

// `Entry` has a `name` (std::string or std::string_view). Entries keep their address when more
// are added (a deque), so a reference from find() stays valid. add() is for start-up (the
// built-in list, a test's own method); it is not safe while other threads look names up.
template <class Entry>
class Registry {
 public:
  Registry(std::string what, std::vector<Entry> entries) : what_(std::move(what)) {
    for (Entry& e : entries) add(std::move(e));
  }

  // A name already taken is an error: two entries under one name would make lookups depend on order.
  const Entry& add(Entry entry) {
    DSP_DEMAND(!lookup(entry.name), "internal: " << what_ << " '" << entry.name << "' is registered twice");
    entries_.push_back(std::move(entry));
    return entries_.back();
  }

  // nullptr when `name` is not registered.
  const Entry* lookup(std::string_view name) const {
    for (const Entry& e : entries_)
      if (std::string_view(e.name) == name) return &e;
    return nullptr;
  }

  // The entry of `name`; an unknown name throws Error naming it, the nearest name and all of them.
  const Entry& find(std::string_view name) const {
    if (const Entry* e = lookup(name)) return *e;
    DSP_FAIL(unknown_name_message(what_, std::string(name), names()));
  }

  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const Entry& e : entries_) out.emplace_back(e.name);
    return out;
  }

  const std::string& what() const { return what_; }
  auto begin() const { return entries_.begin(); }
  auto end() const { return entries_.end(); }
  std::size_t size() const { return entries_.size(); }
  bool empty() const { return entries_.empty(); }
  const Entry& front() const { return entries_.front(); }

 private:
  std::string what_;
  std::deque<Entry> entries_;
};

}  // namespace dspbench
