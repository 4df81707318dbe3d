// DICOM: a length sanity check run before GDCM opens a file. GDCM sizes a gdcm::ByteValue from
// the element's declared length before it reads the value, so one forged length in a tiny file
// costs gigabytes (found by fuzz_dicom). This walk reads only element headers (tag, VR, length)
// and refuses a file where a declared length runs past the end of the file; it does not
// interpret any value except the transfer syntax UID. It also refuses what the standard never
// allows (a stray (fffe,xxxx) tag, an element inside encapsulated Pixel Data), where GDCM's
// recovery reads on from a guessed place. Where it cannot follow the encoding (deflated data,
// UN of undefined length) it stops and leaves the file to GDCM, which runs in the guarded child
// (guarded_child.h) anyway.
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string_view>
#include <vector>

#include "io_medical/dicom_internal.h"

namespace dasray::dicom_detail {

namespace {

constexpr std::uint32_t kUndefined = 0xffffffffu;
constexpr std::uint64_t kOpenEnd = ~std::uint64_t{0};

// A read-only view of a whole file (mmap: only the headers we look at are paged in).
class MappedFile {
 public:
  explicit MappedFile(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return;
    struct stat st {};
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
      void* p = ::mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ, MAP_PRIVATE, fd, 0);
      if (p != MAP_FAILED) {
        data_ = static_cast<const unsigned char*>(p);
        size_ = static_cast<std::size_t>(st.st_size);
      }
    }
    ::close(fd);
  }
  ~MappedFile() {
    if (data_) ::munmap(const_cast<unsigned char*>(data_), size_);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  const unsigned char* data() const { return data_; }
  std::size_t size() const { return size_; }

 private:
  const unsigned char* data_ = nullptr;
  std::size_t size_ = 0;
};

// VRs with a 2-byte reserved field and a 4-byte length in explicit VR (PS3.5 7.1.2).
bool has_long_length(std::string_view vr) {
  for (std::string_view v : {"OB", "OD", "OF", "OL", "OV", "OW", "SQ", "SV", "UC", "UN", "UR", "UT", "UV"})
    if (vr == v) return true;
  return false;
}

bool looks_like_vr(const unsigned char* p) { return p[0] >= 'A' && p[0] <= 'Z' && p[1] >= 'A' && p[1] <= 'Z'; }

std::string hex4(unsigned v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04x", v & 0xffffu);
  return buf;
}

class LengthWalk {
 public:
  LengthWalk(const unsigned char* data, std::size_t size) : p_(data), size_(size) {}

  // The message for the first element whose length runs past the end, or empty.
  std::string run(std::size_t start) {
    pos_ = start;
    explicit_ = pos_ + 6 <= size_ && looks_like_vr(p_ + pos_ + 4);
    bool in_meta = true;
    while (pos_ + 8 <= size_) {
      while (!open_.empty() && open_.back().end != kOpenEnd && pos_ >= open_.back().end) open_.pop_back();
      limit_ = size_;
      for (const Open& o : open_) limit_ = std::min<std::uint64_t>(limit_, o.end);
      const unsigned group = u16(pos_, in_meta || little_);
      if (in_meta && group != 0x0002 && open_.empty()) {
        // The data set proper: the encoding the transfer syntax names, explicit VR by sniffing
        // (as GDCM does, so a file that mislabels implicit/explicit is still followed).
        in_meta = false;
        if (deflated_) return {};  // the rest is zlib data: GDCM inflates it
        explicit_ = looks_like_vr(p_ + pos_ + 4);
        continue;
      }
      const bool little = in_meta || little_;
      const std::string problem = step(group, u16(pos_ + 2, little), little, in_meta);
      if (!problem.empty() || stopped_) return problem;
    }
    return {};
  }

 private:
  struct Open {
    std::uint64_t end;  // kOpenEnd: undefined length, closed by a delimiter
    bool fragments;     // encapsulated pixel data: items are raw bytes, not data sets
  };

  unsigned u16(std::size_t at, bool little) const {
    return little ? p_[at] | p_[at + 1] << 8 : p_[at] << 8 | p_[at + 1];
  }
  std::uint32_t u32(std::size_t at, bool little) const {
    const std::uint32_t a = u16(at, little), b = u16(at + 2, little);
    return little ? a | b << 16 : a << 16 | b;
  }
  std::size_t left_after(std::size_t header) const { return size_ - pos_ - header; }

  std::string too_long(unsigned group, unsigned element, std::uint64_t length, std::size_t header) const {
    const std::size_t left = left_after(header);
    if (group == 0x7fe0 && element == 0x0010)  // the common case: a file cut short
      return "Pixel Data is truncated: " + std::to_string(left) + " bytes left in the file, " +
             std::to_string(length) + " expected";
    return "element (" + hex4(group) + "," + hex4(element) + ") declares " + std::to_string(length) +
           " bytes, only " + std::to_string(left) + " left in the file (corrupt or truncated)";
  }

  // Whether an element (header, then `length` bytes unless undefined) fits: in the file, and
  // within the defined-length item or sequence that holds it (else GDCM's recovery reads on
  // from a guessed place, and a later "length" is whatever bytes it lands on).
  std::string check_fits(unsigned group, unsigned element, std::size_t header, std::uint32_t length) const {
    const std::uint64_t value = length == kUndefined ? 0 : length;
    if (value > left_after(header)) return too_long(group, element, value, header);
    if (pos_ + header + value > limit_)
      return "element (" + hex4(group) + "," + hex4(element) + ") runs past the end of the item holding it " +
             "(corrupt file)";
    return {};
  }

  // One element header at pos_; moves past it (into it, for sequences and items).
  std::string step(unsigned group, unsigned element, bool little, bool in_meta) {
    const bool in_fragments = !open_.empty() && open_.back().fragments;
    if (group == 0xfffe) {  // items and delimiters: tag and a 4-byte length, no VR
      const std::uint32_t length = u32(pos_ + 4, little);
      const std::string problem = check_fits(group, element, 8, element == 0xe000 ? length : 0);
      if (!problem.empty()) return problem;
      if (element == 0xe000 && in_fragments) {
        if (length == kUndefined) return "a Pixel Data fragment has undefined length (corrupt file)";
        pos_ += 8 + std::size_t{length};  // a fragment: raw codec bytes
      } else if (element == 0xe000) {
        open_.push_back({length == kUndefined ? kOpenEnd : pos_ + 8 + length, false});
        pos_ += 8;
      } else if (element == 0xe00d || element == 0xe0dd) {
        if (!open_.empty() && open_.back().end == kOpenEnd) open_.pop_back();
        pos_ += 8;
      } else {
        return "tag (fffe," + hex4(element) + ") is neither an item nor a delimiter (corrupt file)";
      }
      return {};
    }
    if (in_fragments)  // only items belong in encapsulated pixel data
      return "element (" + hex4(group) + "," + hex4(element) + ") inside encapsulated Pixel Data (corrupt file)";

    std::size_t header = 8;
    std::uint32_t length = 0;
    std::string_view vr;
    // No VR where explicit VR should have one: GDCM reads on as implicit VR (broken writers
    // mix the two), and so does this walk.
    if ((explicit_ || in_meta) && !looks_like_vr(p_ + pos_ + 4)) explicit_ = in_meta = false;
    if (explicit_ || in_meta) {
      vr = std::string_view(reinterpret_cast<const char*>(p_ + pos_ + 4), 2);
      if (has_long_length(vr)) {
        if (pos_ + 12 > size_) return stop();  // a header cut short at the end: GDCM decides
        header = 12;
        length = u32(pos_ + 8, little);
      } else {
        length = u16(pos_ + 6, little);
      }
    } else {
      length = u32(pos_ + 4, little);
    }
    const bool pixel_data = group == 0x7fe0 && element == 0x0010;
    if (std::string problem = check_fits(group, element, header, length); !problem.empty()) return problem;
    if (length == kUndefined) {
      // A sequence, or encapsulated pixel data; UN with undefined length holds implicit VR
      // data inside explicit VR, which this walk does not follow.
      if (vr == "UN") return stop();
      const bool fragments = pixel_data || vr == "OB" || vr == "OW";
      open_.push_back({kOpenEnd, fragments});
      pos_ += header;
      return {};
    }
    if (in_meta && group == 0x0002 && element == 0x0010) note_transfer_syntax(pos_ + header, length);
    // Sequences of defined length: walk their items too (in implicit VR, a value that starts
    // with an item tag is a sequence, the way GDCM tells).
    const bool sequence = vr == "SQ" || (vr.empty() && !pixel_data && length >= 8 && u16(pos_ + header, little) == 0xfffe &&
                                         u16(pos_ + header + 2, little) == 0xe000);
    if (sequence) {
      open_.push_back({pos_ + header + length, false});
      pos_ += header;
    } else {
      pos_ += header + std::size_t{length};
    }
    return {};
  }

  void note_transfer_syntax(std::size_t at, std::size_t length) {
    std::string uid(reinterpret_cast<const char*>(p_ + at), length);
    while (!uid.empty() && (uid.back() == '\0' || uid.back() == ' ')) uid.pop_back();
    little_ = uid != "1.2.840.10008.1.2.2";        // Explicit VR Big Endian (retired)
    deflated_ = uid == "1.2.840.10008.1.2.1.99";  // Deflated Explicit VR Little Endian
  }

  std::string stop() {
    stopped_ = true;
    return {};
  }

  const unsigned char* p_;
  std::size_t size_;
  std::size_t pos_ = 0;
  std::uint64_t limit_ = 0;  // end of the innermost defined-length item or sequence, or of the file
  bool explicit_ = true, little_ = true, deflated_ = false, stopped_ = false;
  std::vector<Open> open_;
};

}  // namespace

LengthCheck check_element_lengths(const std::string& path) {
  const MappedFile file(path);
  if (!file.data() || file.size() < 8) return {};
  const bool preamble = file.size() >= 132 && std::memcmp(file.data() + 128, "DICM", 4) == 0;
  LengthCheck check;
  check.has_preamble = preamble;
  check.problem = LengthWalk(file.data(), file.size()).run(preamble ? 132 : 0);
  return check;
}

}  // namespace dasray::dicom_detail
