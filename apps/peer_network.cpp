// The loaded network of a sample and its binary form for peer engines.
// SPDX-License-Identifier: MIT
#include "apps/peer_network.hpp"

#include <cstdint>
#include <cstring>

#include "core/io/text_file.hpp"

namespace dem::app {

PeerNetwork peer_network(const Packing& packing, const std::vector<Bond>& bonds,
                         const NetworkTopology& topology) {
  PeerNetwork network;
  network.h = packing.cell.h();
  std::vector<std::uint32_t> number(packing.x.size(), UINT32_MAX);
  for (std::size_t p = 0; p < packing.x.size(); ++p) {
    if (topology.component[p] < 0) continue;
    number[p] = static_cast<std::uint32_t>(network.x.size());
    network.x.push_back(packing.x[p]);
    network.radius.push_back(packing.radius[p]);
  }
  for (const Bond& b : bonds) {
    if (number[b.i] == UINT32_MAX) continue;  // both ends lie in one component
    Bond kept = b;
    kept.i = number[b.i];
    kept.j = number[b.j];
    network.bonds.push_back(kept);
  }
  return network;
}

namespace {

template <typename T>
void append(std::string& out, T value) {
  static_assert(sizeof(T) == 4 || sizeof(T) == 8);
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

}  // namespace

void write_peer_network(const PeerNetwork& network, const std::string& path) {
  static_assert(sizeof(double) == 8);
  const std::uint16_t probe = 1;
  if (*reinterpret_cast<const unsigned char*>(&probe) != 1)
    throw std::runtime_error("write_peer_network: the file is little endian; this host is not");
  std::string out = "DEMPCNET";
  append<std::uint32_t>(out, 1);
  append<std::uint32_t>(out, 0);
  append<std::uint64_t>(out, network.x.size());
  append<std::uint64_t>(out, network.bonds.size());
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) append(out, network.h(r, c));
  for (std::size_t p = 0; p < network.x.size(); ++p) {
    for (int d = 0; d < 3; ++d) append(out, network.x[p][d]);
    append(out, network.radius[p]);
  }
  for (const Bond& b : network.bonds) {
    append(out, double(b.i));
    append(out, double(b.j));
    for (int d = 0; d < 3; ++d) append(out, double(b.image[d]));
    append(out, b.normal);
    append(out, b.shear);
    append(out, b.bending);
    append(out, b.twisting);
  }
  write_file_atomically(path, out);
}

}  // namespace dem::app
