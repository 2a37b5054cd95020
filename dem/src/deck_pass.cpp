#include "deck_pass.hpp"

#include "sift/dem/deck.hpp"

namespace sift::dem {

template <class D>
std::int64_t DeckPass<D>::run(DeckScratch& s, std::size_t lo, std::size_t hi) const {
  const double* __restrict radius = particles.radius.data();
  const Vec3* __restrict x = particles.x.data();
  std::int64_t contacts = 0;
  s.deepest.clear();
  DeckTouch touch[kMaxDeckTouches];
  ContactBatch& b = s.batch;
  // First the slots that can have deck contacts (live, within the deck's reach or holding a history to
  // end), found without branches: in a thin bed which sphere is near the deck is a coin toss, and the
  // mispredicted branches of a test per sphere cost more than the contacts.
  std::size_t k = 0;
  {  // (the restrict pointers' scope: the loop below writes deck_touches)
    s.near.resize(hi - lo + 1);
    std::uint32_t* __restrict cand = s.near.data();
    const std::uint8_t* __restrict touched = particles.deck_touches.data();
    for (std::size_t i = lo; i < hi; ++i) {
      cand[k] = static_cast<std::uint32_t>(i);
      k += static_cast<std::size_t>((dead[i] == 0) &
                                    (deck.within_reach(x[i] - deck_shift, radius[i]) | (touched[i] != 0)));
    }
  }
  for (std::size_t q = 0; q < k; ++q) {
    const std::size_t i = s.near[q];
    const double ri = radius[i];
    std::int64_t hole = kHoleNotLooked;
    const int nt = deck.touches(x[i] - deck_shift, ri, touch, &hole);
    if (holes) holes[i] = hole;
    if (nt == 0 && particles.deck_touches[i] == 0) continue;  // off the deck: leave its history alone
    DeckHistory& dh = particles.deck_history[i];
    std::int64_t keys[kMaxDeckTouches];
    int slot_of[kMaxDeckTouches];
    for (int m = 0; m < nt; ++m) keys[m] = touch[m].feature;
    dh.assign(keys, nt, slot_of);
    const Vec3 vi = particles.v[i], wi = particles.w[i];
    for (int m = 0; m < nt; ++m) {
      const int c = b.size++;
      const Vec3& n = touch[m].normal;
      // A deck is a body of infinite radius that does not spin: R_bar = R_i, and no spin term of its own.
      const Vec3 vrel = contact_velocity(vi, wi, ri, deck_velocity, Vec3{}, 0.0, n);
      b.nx[c] = n.x;
      b.ny[c] = n.y;
      b.nz[c] = n.z;
      b.overlap[c] = touch[m].overlap;
      b.sqrt_rbar[c] = particles.sqrt_radius[i];
      b.vx[c] = vrel.x;
      b.vy[c] = vrel.y;
      b.vz[c] = vrel.z;
      TangentialHistory* h = slot_of[m] >= 0 ? &dh.h[slot_of[m]] : nullptr;
      b.set_history(c, h ? h->xi : Vec3{});
      s.sphere[c] = static_cast<std::uint32_t>(i);
      s.history[c] = h;
      if (b.full()) flush(s);
    }
    particles.deck_touches[i] = static_cast<std::uint8_t>(nt);
    contacts += nt;
  }
  flush(s);
  return contacts;
}

// Resolves the queued deck contacts, keeps their histories and adds the loads on the spheres.
template <class D>
void DeckPass<D>::flush(DeckScratch& s) const {
  ContactBatch& b = s.batch;
  if (b.size == 0) return;
  b.resolve(law, dt);
  for (int c = 0; c < b.size; ++c) {
    if (s.history[c]) s.history[c]->xi = b.history(c);
    const std::uint32_t i = s.sphere[c];
    const double ri = particles.radius[i];
    if (OverlapWatch::suspect(b.overlap[c], ri))
      s.deepest.check(b.overlap[c], ri, ri, heaviest_inv_mass, i, 0, true);
    particles.load[i] += b.result(c).load_on(+1.0, ri);
  }
  b.size = 0;
}

template struct DeckPass<NoDeck>;
template struct DeckPass<FlatDeck>;
template struct DeckPass<PerforatedDeck>;

}  // namespace sift::dem
