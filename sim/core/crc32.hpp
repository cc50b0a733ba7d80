#pragma once
// CRC-32 (IEEE 802.3), through Boost.CRC: recordings' chunks and the motion link's datagrams.
#include <cstddef>
#include <cstdint>

#include <boost/crc.hpp>

namespace cabsim {

inline std::uint32_t crc32_ieee(const void* data, std::size_t size) {
  boost::crc_32_type crc;
  crc.process_bytes(data, size);
  return crc.checksum();
}

}  // namespace cabsim
