// sbm_sdp_ram: simple dual-port RAM, one write port and one registered read port (block-RAM inferable).
// Read: rdata <= mem[raddr] on a clock edge with re = 1 (1 cycle latency; a collision with a write, see
// below, returns an undefined word). OUTREG = 1 adds an output register, also advancing on re
// (2 cycles latency): a block RAM's clock-to-output (about 4.3 ns on ECP5) then ends at a flip-flop
// instead of in the logic behind it. OUTREG = 2 adds two (3 cycles latency): the first has only the
// second as its load, so it can sit beside the RAM however far the logic behind it is placed.
// Contents start at zero in simulation (see below).
// A read and a write of one address in the same clock (a collision) return an undefined word. The users
// collide only while their address pipelines refill after a reset (delay lines holding addresses of no step,
// or of steps before the reset); within and between frames each reads a column at least one step before
// writing it back, and rows have at least 4 columns. Such a word is discarded: every user restarts what it
// keeps at a frame's first row. `no_rw_check` lets the synthesis build no collision bypass (an address
// compare whose result would reach a multiplexer on every output bit). Simulation returns the inverted old
// word on a collision, so that the tests would see a collision whose word is used.
// The word is stored as SLICE-bit memories side by side. The default slice is the width at which one
// 16-Kbit block RAM (ECP5 DP16KD: 512 x 36, 1024 x 18, 2048 x 9, ...) holds DEPTH words, so each slice is
// one RAM deep: a memory as one wide array may instead be built from RAMs of half the depth and twice the
// width, with a multiplexer behind every output bit whose select (a registered address bit) reaches them all.
// Addresses: AREG = 0 takes them from the ports as they are (0 cycles). AREG = 1 registers them once per slice
// (+1 cycle on both addresses), AREG = 2 once per group of AGRP slices and then per slice (+2), so that a
// slice's address register can sit beside it when the slices are placed far apart.
`default_nettype none
module sbm_sdp_ram #(
    parameter integer WIDTH = 16,
    parameter integer DEPTH = 640,
    parameter integer AW    = 10,
    parameter integer OUTREG = 0,
    parameter integer AREG  = 0,     // address register levels: 0, 1 or 2 (above)
    parameter integer AGRP  = 6,     // slices per first-level address register (AREG = 2)
    parameter integer SLICE = (DEPTH <= 512) ? 36 : (DEPTH <= 1024) ? 18 : (DEPTH <= 2048) ? 9 :
                              (DEPTH <= 4096) ? 4 : (DEPTH <= 8192) ? 2 : 1
) (
    input  wire             clk,
    input  wire             we,
    input  wire [AW-1:0]    waddr,
    input  wire [WIDTH-1:0] wdata,
    input  wire             re,
    input  wire [AW-1:0]    raddr,
    output reg  [WIDTH-1:0] rdata
);
    localparam integer NS = (WIDTH + SLICE - 1) / SLICE;   // slices; the last may be narrower
    localparam integer NAG = (AREG >= 2) ? (NS + AGRP - 1) / AGRP : 1;   // first-level address registers
    wire [NAG*AW-1:0] wa1_v, ra1_v;
    reg [WIDTH-1:0] q;
    genvar si;
    generate
        for (si = 0; si < NS; si = si + 1) begin : g_slice
            localparam integer LO = si * SLICE;
            localparam integer SW = (WIDTH - LO < SLICE) ? WIDTH - LO : SLICE;
            (* no_rw_check *) reg [SW-1:0] mem [0:DEPTH-1];
            wire [AW-1:0] wa, ra;     // this slice's addresses
            if (AREG == 0) begin : g_a0
                assign wa = waddr;
                assign ra = raddr;
            end else begin : g_areg
                // the slice's own copy, loaded from its group's (AREG = 2) or the ports (AREG = 1: wa1_v)
                localparam integer G = (AREG >= 2) ? si / AGRP : 0;
                reg [AW-1:0] wa2, ra2;
                initial begin wa2 = {AW{1'b0}}; ra2 = {AW{1'b0}}; end
                (* keep *) always @(posedge clk) if (we) wa2 <= wa1_v[G*AW +: AW];
                (* keep *) always @(posedge clk) if (re) ra2 <= ra1_v[G*AW +: AW];
                assign wa = wa2;
                assign ra = ra2;
            end
`ifndef SYNTHESIS
            // Contents and q start at zero in simulation only (no X in Icarus). Synthesis cannot give a
            // block RAM's output an initial value; it would emulate one with a multiplexer on every output
            // bit. An ECP5 block RAM starts at zero anyway, and no user depends on it: every user ignores
            // or overwrites a word before its first row. (An init loop per slice also costs Yosys minutes:
            // B has 158 slices of 1,920 words.)
            integer k;
            initial begin
                for (k = 0; k < DEPTH; k = k + 1) mem[k] = {SW{1'b0}};
                q[LO +: SW] = {SW{1'b0}};
            end
`endif
            always @(posedge clk) if (we) mem[wa] <= wdata[LO +: SW];
`ifdef SYNTHESIS
            always @(posedge clk) if (re) q[LO +: SW] <= mem[ra];
`else
            always @(posedge clk)
                if (re) q[LO +: SW] <= mem[ra] ^ {SW{we && (ra == wa)}};   // collision: garbage
`endif
        end
        // the first level of the address registers: one per group of AGRP slices (AREG = 2), else the
        // ports as they are
        if (AREG >= 2) begin : g_agrp
            for (si = 0; si < NAG; si = si + 1) begin : g_grp
                reg [AW-1:0] wa1, ra1;
                initial begin wa1 = {AW{1'b0}}; ra1 = {AW{1'b0}}; end
                (* keep *) always @(posedge clk) if (we) wa1 <= waddr;
                (* keep *) always @(posedge clk) if (re) ra1 <= raddr;
                assign wa1_v[si * AW +: AW] = wa1;
                assign ra1_v[si * AW +: AW] = ra1;
            end
        end else begin : g_aport
            assign wa1_v = waddr;
            assign ra1_v = raddr;
            if (AREG == 0) begin : g_unused
                /* verilator lint_off UNUSEDSIGNAL */
                wire unused_a1 = ^wa1_v ^ ^ra1_v;   // AREG = 0: the slices take the ports directly
                /* verilator lint_on UNUSEDSIGNAL */
            end
        end
    endgenerate
    generate
        if (OUTREG >= 2) begin : g_outreg2
            reg [WIDTH-1:0] q1;
            initial begin q1 = {WIDTH{1'b0}}; rdata = {WIDTH{1'b0}}; end
            always @(posedge clk) if (re) begin q1 <= q; rdata <= q1; end
        end else if (OUTREG == 1) begin : g_outreg
            initial rdata = {WIDTH{1'b0}};
            always @(posedge clk) if (re) rdata <= q;
        end else begin : g_direct
            always @* rdata = q;
        end
    endgenerate
endmodule
`default_nettype wire
