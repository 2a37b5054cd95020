#include "pair_pass.hpp"

#include <algorithm>
#include <cmath>

namespace sift::dem {

void PairScratch::find_ghosts(const NeighborList& list, std::size_t lo, std::size_t hi) {
  const auto offsets = list.offsets();
  const auto nbr = list.neighbors();
  ghost_slot.clear();
  for (std::size_t i = lo; i < hi; ++i)
    for (std::uint32_t k = offsets[i]; k < offsets[i + 1]; ++k)
      if (nbr[k] < lo || nbr[k] >= hi) ghost_slot.push_back(nbr[k]);
  std::sort(ghost_slot.begin(), ghost_slot.end());
  ghost_slot.erase(std::unique(ghost_slot.begin(), ghost_slot.end()), ghost_slot.end());
  ghost_load.assign(ghost_slot.size(), Load{});
}

std::size_t PairScratch::memory_bytes() const {
  return sizeof(PairScratch) + (ghost_slot.capacity() + pruned.capacity()) * sizeof(std::uint32_t) +
         ghost_load.capacity() * sizeof(Load);
}

// The candidate pairs are taken a chunk at a time: first the touching test over the whole chunk in SIMD
// lanes, then the touching ones queue up and are resolved a batch at a time by the SIMD kernel.
std::int64_t PairPass::run(PairScratch& s, std::size_t lo, std::size_t hi, double prune_skin) const {
  const Vec3* __restrict x = particles.x.data();
  const double* __restrict radius = particles.radius.data();
  const std::uint32_t* __restrict offsets = list.offsets().data();
  const std::uint32_t* __restrict nbr = list.neighbors().data();
  const std::uint32_t* __restrict owner = list.owners().data();
  std::uint8_t* __restrict touching = list.touching().data();
  TangentialHistory* __restrict hist = list.history().data();
  std::fill(s.ghost_load.begin(), s.ghost_load.end(), Load{});  // own slots were cleared by the kick
  s.deepest.clear();

  const bool full = prune_skin >= 0.0;
  const std::uint32_t first_entry = offsets[lo];
  const std::size_t candidates = full ? offsets[hi] - first_entry : s.pruned.size();
  if (full) s.pruned.clear();
  PairScratch::CandidateChunk& ch = s.chunk;
  PairScratch::Queue& q = s.queue;
  std::int64_t contacts = 0;
  int queued = 0;
  for (std::size_t c0 = 0; c0 < candidates; c0 += PairScratch::CandidateChunk::kSize) {
    const int n =
        static_cast<int>(std::min<std::size_t>(PairScratch::CandidateChunk::kSize, candidates - c0));
    if (full)
      for (int e = 0; e < n; ++e) ch.k[e] = first_entry + static_cast<std::uint32_t>(c0 + e);
    else
      std::copy_n(s.pruned.data() + c0, n, ch.k);
#pragma omp simd
    for (int e = 0; e < n; ++e) {
      const std::uint32_t k = ch.k[e];
      const std::uint32_t i = owner[k], j = nbr[k];
      const Vec3 d = box.wrap(x[i] - x[j]);
      const double reach = radius[i] + radius[j];
      const double r2 = norm2(d);
      const double near = reach + prune_skin;
      ch.dx[e] = d.x;
      ch.dy[e] = d.y;
      ch.dz[e] = d.z;
      ch.r2[e] = r2;
      ch.reach[e] = reach;
      ch.touches[e] = r2 < reach * reach ? 1 : 0;
      ch.near[e] = r2 < near * near ? 1 : 0;
    }
    if (full && prune_skin > 0.0) {
      const std::size_t kept = s.pruned.size();
      s.pruned.resize(kept + static_cast<std::size_t>(n));
      std::size_t m = kept;
      for (int e = 0; e < n; ++e) {
        s.pruned[m] = ch.k[e];  // written always, kept only for a near pair
        m += ch.near[e];
      }
      s.pruned.resize(m);
    }
    int hits = 0;
    for (int e = 0; e < n; ++e) {
      const std::uint32_t k = ch.k[e];
      const std::uint8_t now = ch.touches[e];
      // One branch, on contacts that end (rare), not on the pairs that touch (frequent, unpredictable).
      if (touching[k] > now) hist[k] = {};  // the contact ended: its history goes with it
      touching[k] = now;
      ch.hit[hits] = e;  // written always, kept only for a touching pair
      hits += now;
    }
    for (int h = 0; h < hits; ++h) {
      const int e = ch.hit[h];
      const std::uint32_t k = ch.k[e];
      contacts += owner[k] < owned ? 1 : 0;
      q.k[queued] = k;
      q.i[queued] = owner[k];
      q.j[queued] = nbr[k];
      q.dx[queued] = ch.dx[e];
      q.dy[queued] = ch.dy[e];
      q.dz[queued] = ch.dz[e];
      q.r2[queued] = ch.r2[e];
      q.reach[queued] = ch.reach[e];
      if (++queued == PairScratch::Queue::kCapacity) {
        flush(s, queued, lo, hi);
        queued = 0;
      }
    }
  }
  flush(s, queued, lo, hi);
  return contacts;
}

// Resolves the queued pairs and adds their loads: sphere i's own slot, and j's own slot or ghost.
void PairPass::flush(PairScratch& s, int count, std::size_t lo, std::size_t hi) const {
  PairScratch::Queue& q = s.queue;
  ContactBatch& b = s.batch;
  if (count == 0) return;
  b.size = count;
  const Vec3* __restrict v = particles.v.data();
  const Vec3* __restrict w = particles.w.data();
  const double* __restrict radius = particles.radius.data();
  TangentialHistory* __restrict hist = list.history().data();
  Load* __restrict load = particles.load.data();
  for (int c = 0; c < count; ++c) {  // gather
    const std::uint32_t i = q.i[c], j = q.j[c];
    const Vec3 dv = v[i] - v[j];
    const double ri = radius[i], rj = radius[j];
    const Vec3 ws = ri * w[i] + rj * w[j];
    b.vx[c] = dv.x;
    b.vy[c] = dv.y;
    b.vz[c] = dv.z;
    q.wx[c] = ws.x;
    q.wy[c] = ws.y;
    q.wz[c] = ws.z;
    b.sqrt_rbar[c] = ri * rj;  // made sqrt(R_bar) below
    b.set_history(c, hist[q.k[c]].xi);
  }
#pragma omp simd
  for (int c = 0; c < count; ++c) {  // contact geometry; the relative velocity as contact_velocity has it
    const double dist = std::sqrt(q.r2[c]);
    const Vec3 n = Vec3{q.dx[c], q.dy[c], q.dz[c]} * (1.0 / dist);
    const Vec3 vrel = Vec3{b.vx[c], b.vy[c], b.vz[c]} - cross(Vec3{q.wx[c], q.wy[c], q.wz[c]}, n);
    b.nx[c] = n.x;
    b.ny[c] = n.y;
    b.nz[c] = n.z;
    b.overlap[c] = q.reach[c] - dist;
    b.sqrt_rbar[c] = std::sqrt(b.sqrt_rbar[c] / q.reach[c]);  // R_bar = R_i R_j / (R_i + R_j)
    b.vx[c] = vrel.x;
    b.vy[c] = vrel.y;
    b.vz[c] = vrel.z;
  }
  b.resolve(law, dt);
  for (int c = 0; c < count; ++c) {  // scatter
    const std::uint32_t i = q.i[c], j = q.j[c];
    hist[q.k[c]].xi = b.history(c);
    const ContactResult r = b.result(c);
    const double ri = radius[i], rj = radius[j];
    if (OverlapWatch::suspect(b.overlap[c], std::min(ri, rj)))  // almost never: the arguments only then
      s.deepest.check(b.overlap[c], std::min(ri, rj), ri * rj / (ri + rj),
                      std::min(particles.inv_mass[i], particles.inv_mass[j]), i, j, false);
    load[i] += r.load_on(+1.0, ri);
    const Load lj = r.load_on(-1.0, rj);
    if (j >= lo && j < hi) {
      load[j] += lj;
    } else {
      const auto it = std::lower_bound(s.ghost_slot.begin(), s.ghost_slot.end(), j);
      s.ghost_load[static_cast<std::size_t>(it - s.ghost_slot.begin())] += lj;
    }
  }
  b.size = 0;
}

}  // namespace sift::dem
