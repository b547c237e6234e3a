#include "ui/background_job.h"

#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <thread>

namespace relume {
namespace {

template <class T>
std::optional<Expected<T>> waitFor(BackgroundJob<T>& job) {
  for (int i = 0; i < 500; ++i) {  // 5 s at most
    if (auto r = job.take()) return r;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return std::nullopt;
}

TEST(BackgroundJob, DeliversTheResultAndProgress) {
  BackgroundJob<int> job;
  EXPECT_FALSE(job.active());
  job.start([](JobControl& c) -> Expected<int> {
    c.setPhase("working");
    c.setProgress(0.5f);
    return 42;
  });
  EXPECT_TRUE(job.active());
  auto r = waitFor(job);
  ASSERT_TRUE(r.has_value());
  ASSERT_TRUE(r->ok());
  EXPECT_EQ(r->value(), 42);
  EXPECT_FALSE(job.active());
  EXPECT_FALSE(job.take().has_value());
}

TEST(BackgroundJob, ExceptionsBecomeErrors) {
  BackgroundJob<int> job;
  job.start([](JobControl&) -> Expected<int> { throw std::runtime_error("broken file x.exr"); });
  auto r = waitFor(job);
  ASSERT_TRUE(r.has_value());
  ASSERT_FALSE(r->ok());
  EXPECT_EQ(r->error().message, "broken file x.exr");
}

TEST(BackgroundJob, CancelStopsTheWork) {
  BackgroundJob<int> job;
  job.start([](JobControl& c) -> Expected<int> {
    while (!c.cancelled()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return Error{"cancelled"};
  });
  job.cancel();
  auto r = waitFor(job);
  ASSERT_TRUE(r.has_value());
  ASSERT_FALSE(r->ok());
  EXPECT_EQ(r->error().message, "cancelled");
}

TEST(BackgroundJob, StartingAgainReplacesTheRunningJob) {
  BackgroundJob<int> job;
  job.start([](JobControl& c) -> Expected<int> {
    while (!c.cancelled()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return 1;
  });
  job.start([](JobControl&) -> Expected<int> { return 2; });
  auto r = waitFor(job);
  ASSERT_TRUE(r.has_value() && r->ok());
  EXPECT_EQ(r->value(), 2);
}

}  // namespace
}  // namespace relume
