// Plain Verilator C++ harness: streams a raw frame file through stereo_bm_core with no Python in the loop.
// Usage: harness <frame.bin> <width> <height> <frames> <out.bin>
//   frame.bin: width*height little-endian uint16 beats {right, left}; out.bin: int16 disparities.
// Prints: cycles, pixels, wall seconds, simulated pixels per second.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstdint>
#include <vector>
#include "Vstereo_bm_core.h"
#include "verilated.h"

int main(int argc, char** argv) {
    if (argc < 6) { std::fprintf(stderr, "usage: %s frame.bin width height frames out.bin\n", argv[0]); return 2; }
    const int w = std::atoi(argv[2]), h = std::atoi(argv[3]), nframes = std::atoi(argv[4]);
    std::vector<uint16_t> beats(size_t(w) * h);
    FILE* f = std::fopen(argv[1], "rb");
    if (!f || std::fread(beats.data(), 2, beats.size(), f) != beats.size()) { std::perror("frame"); return 2; }
    std::fclose(f);
    VerilatedContext ctx;
    Vstereo_bm_core top(&ctx);
    top.cfg_width = w; top.cfg_height = h; top.cfg_cap = 31; top.cfg_texture = 10; top.cfg_uniqueness = 15;
    top.cfg_min_disp = 0;
    top.cfg_fb = 160000;
    top.err_clear = 0; top.m_axis_tready = 1; top.s_axis_tvalid = 0; top.rst = 1;
    auto tick = [&]() { top.clk = 0; top.eval(); top.clk = 1; top.eval(); };
    for (int i = 0; i < 4; ++i) tick();
    top.rst = 0; tick();
    const size_t total = size_t(w) * h * nframes;
    std::vector<int16_t> out; out.reserve(total);
    size_t in_i = 0; uint64_t cycles = 0;
    auto t0 = std::chrono::steady_clock::now();
    while (out.size() < total && cycles < 100 * total + 100000) {
        const bool have = in_i < total;
        const size_t k = in_i % beats.size();
        top.s_axis_tvalid = have;
        top.s_axis_tdata = beats[k];
        top.s_axis_tuser = have && k == 0;
        top.s_axis_tlast = have && (k % w) == size_t(w - 1);
        top.clk = 0; top.eval();
        const bool in_fire = top.s_axis_tvalid && top.s_axis_tready;
        const bool out_fire = top.m_axis_tvalid && top.m_axis_tready;
        const int16_t od = int16_t(top.m_axis_tdata);
        top.clk = 1; top.eval();
        ++cycles;
        if (in_fire) ++in_i;
        if (out_fire) out.push_back(od);
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    FILE* o = std::fopen(argv[5], "wb");
    if (o) { std::fwrite(out.data(), 2, out.size(), o); std::fclose(o); }
    std::printf("cycles %llu pixels %zu wall_s %.3f pixels_per_s %.0f\n", (unsigned long long)cycles, out.size(), s,
                out.size() / s);
    top.final();
    return out.size() == total ? 0 : 1;
}
