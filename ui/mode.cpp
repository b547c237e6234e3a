#include "ui/mode.h"

#include <iostream>

namespace relume {

std::atomic<uint64_t> MessageLine::next_stamp_{1};

void EventLog::line(const std::string& text) const { std::cout << "relume: " << text << std::endl; }

void EventLog::error(const std::string& text) const {
  std::cerr << "relume: " << text << std::endl;
}

void EventLog::place(const std::string& key, const std::string& what) {
  if (!test_hooks_ || what.empty()) return;
  std::string& last = placed_[key];
  if (last == what) return;
  last = what;
  line(what);
}

void MessageLine::set(std::string text, bool is_error) {
  text_ = std::move(text);
  error_ = is_error;
  stamp_ = next_stamp_.fetch_add(1);
}

}  // namespace relume
