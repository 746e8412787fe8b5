#include "text_reader.h"

#include <cerrno>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace curvemesh::io::detail {

std::string load_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(Stage::io, ExitCode::input, "cannot read " + path + ": " + std::strerror(errno));
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw Error(Stage::io, ExitCode::input, "cannot read " + path + ": not a regular file");
  in.seekg(0, std::ios::beg);
  std::string data(static_cast<std::size_t>(size), '\0');
  if (!in.read(data.data(), size))
    throw Error(Stage::io, ExitCode::input, "cannot read " + path + ": read failed");
  return data;
}

void Cursor::fail(const std::string& what) const {
  std::size_t line = 1;
  for (std::size_t i = 0; i < pos_ && i < data_.size(); ++i) line += data_[i] == '\n';
  std::ostringstream os;
  os << "cannot read " << path_ << ": " << what << " (near line " << line << ")";
  throw Error(Stage::io, ExitCode::input, os.str());
}

void Cursor::skip_section(std::string_view name) {
  const std::string end = "$End" + std::string(name);
  const std::size_t at = data_.find(end, pos_);
  if (at == std::string::npos) fail("missing " + end);
  pos_ = at + end.size();
}

void Cursor::expect_end(std::string_view name) {
  const std::string end = "$End" + std::string(name);
  if (token() != end) fail("expected " + end);
}

}  // namespace curvemesh::io::detail
