// Log lines as a terminal should show them: a file name or a value holding a line break, an
// escape sequence or bytes that are not UTF-8 is logged with '?' there (printable_line), on the
// console and in a session's log file alike, as error lines are.
#pragma once

#include <spdlog/sinks/sink.h>

#include <memory>
#include <string>
#include <utility>

#include "engine/utf8.h"

namespace mimi {

class PrintableSink final : public spdlog::sinks::sink {
 public:
  explicit PrintableSink(std::shared_ptr<spdlog::sinks::sink> inner) : inner_(std::move(inner)) {}

  void log(const spdlog::details::log_msg& msg) override {
    const std::string text = printable_line(std::string(msg.payload.data(), msg.payload.size()));
    spdlog::details::log_msg shown = msg;
    shown.payload = text;
    inner_->log(shown);
  }
  void flush() override { inner_->flush(); }
  void set_pattern(const std::string& pattern) override { inner_->set_pattern(pattern); }
  void set_formatter(std::unique_ptr<spdlog::formatter> formatter) override {
    inner_->set_formatter(std::move(formatter));
  }

 private:
  std::shared_ptr<spdlog::sinks::sink> inner_;
};

// The sink, its lines made printable.
inline std::shared_ptr<spdlog::sinks::sink> printable(std::shared_ptr<spdlog::sinks::sink> inner) {
  return std::make_shared<PrintableSink>(std::move(inner));
}

}  // namespace mimi
