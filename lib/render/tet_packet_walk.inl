// The packet loop of TetPacket (internal; included by tet_packet.hpp, twice):
// TSUBU_TET_WALK names the member it defines, TSUBU_TET_WALK_ATTRIBUTES
// gives its attributes and TSUBU_TET_WALK_LANES the packet width it takes
// (checked: the eight-lane branches use AVX2 intrinsics, which compile
// only in walk8's AVX2 target, and walk8 is compiled for eight lanes
// only). walk (four lanes) is compiled for the build's target
// (SSE2), walk8 (eight lanes) for AVX2, so that step8 and the consumer's
// AVX2 batch are inlined into the loop instead of called each packet step
// (docs/unstructured_volumes.md, 2026-12-17 00:56). One text for both,
// so that the two loops cannot drift apart.
#if !defined(TSUBU_TET_WALK) || !defined(TSUBU_TET_WALK_ATTRIBUTES) || \
    !defined(TSUBU_TET_WALK_LANES)
#error "tet_packet_walk.inl is included by tet_packet.hpp only"
#endif

// (Inside namespace tsubu::detail.)

template <int W>
template <class Begin, class OnSegment, class End>
TSUBU_TET_WALK_ATTRIBUTES void TetPacket<W>::TSUBU_TET_WALK(const TetMesh& mesh, int count,
                                                            Begin& begin, OnSegment& on_segment,
                                                            End& end, EntryHint* hint) {
  static_assert(W == TSUBU_TET_WALK_LANES,
                "TetPacket: walk takes four lanes (compiled for the build's target), walk8 "
                "eight (compiled for AVX2): call walk_rays_in_lanes");
  State P;
  std::memset(static_cast<void*>(&P), 0, sizeof(P));
  std::optional<Walker> w[W];
  Cursor cur[W];
  int ray[W];
  for (int l = 0; l < W; ++l) ray[l] = -1;
  int active = 0;  // lanes with a walk (bits)
  int next = 0;
  // No active lane's steps_left is below this (each lane's falls by one a
  // packet step, as this does), so the lanes' step limits need a look only
  // when it is 0.
  std::uint64_t check_in = UINT64_MAX;
  // The packet steps done, and per lane the count up to which its cursor's
  // steps and steps_left hold its packet steps: they are added where they
  // are read (the scalar step, the step-limit look), not each packet step.
  std::uint64_t packets = 0, synced[W] = {};
  const auto sync = [&](int l, std::uint64_t upto) {
    const std::uint64_t k = upto - synced[l];
    cur[l].steps_left -= k, cur[l].steps += k;
    synced[l] = upto;
  };
  // Gives lane l the next ray that has something to walk, if any.
  const auto refill = [&](int l) {
    while (next < count) {
      const int i = next++;
      TetRayStart r;
      if (!begin(l, i, r)) continue;
      w[l].emplace(mesh, r.o, r.d);
      LaneSegment<OnSegment> seg{&on_segment, l};
      if (w[l]->start(cur[l], r.t_min, r.t_max, r.start_cells, seg, hint)) {
        load_lane(P, l, cur[l], *w[l]);
        ray[l] = i;
        active |= 1 << l;
        synced[l] = packets;
        check_in = std::min(check_in, cur[l].steps_left);
        return;
      }
      end(l, i);
    }
    active &= ~(1 << l);
    P.cell[l] = 0, P.apex[l] = 0;  // a valid cell for the loads of an idle lane
  };
  for (int l = 0; l < W; ++l) refill(l);
  [[maybe_unused]] const bool avx2 = W == 8 || tet_lanes_avx2();
  constexpr int all = (1 << W) - 1;
  Out out;
  while (active != 0) {
    // The cells of this step (the packet step writes the next ones). Four
    // lanes: one load per lane, as the lanes' cells were stored one by one.
    // Eight: one AVX2 copy (memcpy let GCC split the array into eight
    // scalars kept in several stack slots: ~25 instructions a packet step).
    alignas(32) std::uint32_t cells[W];
    if constexpr (W == 8)
      _mm256_store_si256(reinterpret_cast<__m256i*>(cells),
                         _mm256_load_si256(reinterpret_cast<const __m256i*>(P.cell)));
    else
      for (int l = 0; l < W; ++l) cells[l] = P.cell[l];
    int held = ~active & all;
    if (check_in == 0) [[unlikely]] {
      check_in = UINT64_MAX;
      for (int l = 0; l < W; ++l) {
        if (!(active >> l & 1)) continue;
        sync(l, packets);
        if (cur[l].steps_left == 0)
          held |= 1 << l;  // the scalar step stops the walk
        else
          check_in = std::min(check_in, cur[l].steps_left);
      }
    }
    --check_in;
    int scalar;
    if constexpr (W == 8) {
      scalar = step8(mesh, P, held, out) & active;
      // The lanes read their segments from memory: with step8 inline, GCC
      // kept out's four vectors in registers and spilled and reloaded them
      // around each lane's out-of-line consumer call (~30 instructions a
      // packet step in the exact frame). The empty asm only says that it
      // may read and write `out`, so that it is stored here.
      asm volatile("" : "+m"(out));
    } else
      scalar = (avx2 ? step_avx2(mesh, P, held, out) : step(mesh, P, held, out)) & active;
    ++packets;
    int taken = 0;
    // A hook taking a sixth argument gets the lanes' cells too (this step's,
    // TetSegment::cell of each lane's segment; the stochastic pass's random
    // numbers are keyed by them).
    constexpr bool with_cells = requires {
      on_segment.lanes8(0, out.t0, out.t1, out.v0, out.v1, cells);
    };
    if constexpr (W == 8 && (with_cells ||
                             requires { on_segment.lanes8(0, out.t0, out.t1, out.v0, out.v1); })) {
      // Eight lanes in one call (AVX2 registers); bits 8-15: taken lanes
      // whose walk is over.
      if constexpr (with_cells)
        taken = on_segment.lanes8(active & ~scalar, out.t0, out.t1, out.v0, out.v1, cells);
      else
        taken = on_segment.lanes8(active & ~scalar, out.t0, out.t1, out.v0, out.v1);
      if (taken >> 8 != 0) [[unlikely]] {
        for (int done = taken >> 8; done != 0; done &= done - 1) {
          const int l = std::countr_zero(unsigned(done));
          end(l, ray[l]);
          refill(l);  // stays in taken: the lane loop below skips it
        }
        taken &= all;
      }
    } else if constexpr (requires { on_segment.lanes(0, 0, out.t0, out.t1, out.v0, out.v1); }) {
      // In four-lane halves (SSE registers), each at its lanes' offset.
      const int walking = active & ~scalar;
#pragma GCC unroll 2
      for (int h = 0; h < W; h += 4)
        taken |=
            on_segment.lanes(h, walking >> h & 15, out.t0 + h, out.t1 + h, out.v0 + h, out.v1 + h)
            << h;
    }
    // Unrolled: each lane's branches (the loop's own, the sweep's zero-run
    // test, the compositing) at their own address, so that each is
    // predicted from its own ray's history.
#pragma GCC unroll 8
    for (int l = 0; l < W; ++l) {
      Cursor& c = cur[l];
      // Not the lanes whose segment the batch took (active, not scalar).
      if (!((active & ~taken) >> l & 1)) continue;
      LaneSegment<OnSegment> seg{&on_segment, l};
      bool more;
      if (scalar >> l & 1) [[unlikely]] {
        sync(l, packets - 1);  // the scalar step counts this one
        more = scalar_step(P, l, *w[l], c, seg);
        synced[l] = packets;
      } else {
        more = w[l]->emit_inline(c, cells[l], out.t0[l], out.t1[l], out.v0[l], out.v1[l], seg);
      }
      if (!more) {
        end(l, ray[l]);
        refill(l);
      }
    }
  }
}
