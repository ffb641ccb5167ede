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
// ECP5 synthesis (`SBM_ECP5_BRAM`, which synth/flow.py defines): with OUTREG >= 1 each slice of a RAM of at
// most 2,048 words is a DP16KD instance whose own output register (REGMODE_B = OUTREG) is the first output
// register, so that a block RAM's slow clock-to-output ends inside the RAM whatever the placer does
// (synthesis does not infer that mode itself: YosysHQ/yosys#5814). Same latency and words. x36 slices (at
// most 512 words) and simulation use the inferred memory and fabric registers; tests/test_synth_bram.py
// checks the instance pin for pin against the DP16KD that Yosys infers for the same RAM.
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
    // qo: the word after the RAM's read register and, with OUTREG >= 1, the first output register
    wire [WIDTH-1:0] qo;
`ifdef SBM_ECP5_BRAM
    // the DP16KD mode that holds DEPTH words in one RAM (x18: 1,024 words, x9: 2,048), else 0 (inferred)
    localparam integer BRAM_W = (DEPTH <= 1024) ? 18 : (DEPTH <= 2048) ? 9 : 0;
`endif
    genvar si;
    generate
        for (si = 0; si < NS; si = si + 1) begin : g_slice
            localparam integer LO = si * SLICE;
            localparam integer SW = (WIDTH - LO < SLICE) ? WIDTH - LO : SLICE;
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
`ifdef SBM_ECP5_BRAM
            localparam integer PRIM = (OUTREG >= 1 && BRAM_W > 0 && SW <= BRAM_W) ? 1 : 0;
`else
            localparam integer PRIM = 0;
`endif
            if (PRIM != 0) begin : g_dp16kd
`ifdef SBM_ECP5_BRAM
                // The slice as one DP16KD with its output register (REGMODE_B = OUTREG): port A writes, port
                // B reads; CEB (the RAM's read) and OCEB (its output register) both advance on re. The pins
                // are those Yosys's memory mapping gives the same RAM (x18: the word address in AD[13:4] and
                // the write's byte enables in ADA[1:0]; x9: the address in AD[13:3]), READBEFOREWRITE as it
                // maps a no_rw_check memory; DOB is the first output register's word.
                localparam integer SHIFT = (BRAM_W == 18) ? 4 : 3;
                wire [27:0] wa_x = {{(28 - AW){1'b0}}, wa} << SHIFT;
                wire [27:0] ra_x = {{(28 - AW){1'b0}}, ra} << SHIFT;
                wire [13:0] ada = wa_x[13:0] | ((BRAM_W == 18) ? {12'b0, we, we} : 14'b0);
                wire [13:0] adb = ra_x[13:0];
                wire [17:0] dia = {{(18 - SW){1'b0}}, wdata[LO +: SW]};
                wire [17:0] dob;
                DP16KD #(
                    .DATA_WIDTH_A(BRAM_W), .DATA_WIDTH_B(BRAM_W),
                    .REGMODE_A("NOREG"), .REGMODE_B("OUTREG"),
                    .RESETMODE("ASYNC"), .ASYNC_RESET_RELEASE("ASYNC"),
                    .CSDECODE_A("0b000"), .CSDECODE_B("0b000"),
                    .WRITEMODE_A("READBEFOREWRITE"), .WRITEMODE_B("READBEFOREWRITE"),
                    .CLKAMUX("CLKA"), .CLKBMUX("CLKB"), .GSR("DISABLED")
                ) u_bram (
                    .CLKA(clk), .CEA(1'b1), .OCEA(1'b1), .WEA(we), .RSTA(1'b0),
                    .CSA0(1'b0), .CSA1(1'b0), .CSA2(1'b0),
                    .ADA0(ada[0]), .ADA1(ada[1]), .ADA2(ada[2]), .ADA3(ada[3]), .ADA4(ada[4]), .ADA5(ada[5]),
                    .ADA6(ada[6]), .ADA7(ada[7]), .ADA8(ada[8]), .ADA9(ada[9]), .ADA10(ada[10]),
                    .ADA11(ada[11]), .ADA12(ada[12]), .ADA13(ada[13]),
                    .DIA0(dia[0]), .DIA1(dia[1]), .DIA2(dia[2]), .DIA3(dia[3]), .DIA4(dia[4]), .DIA5(dia[5]),
                    .DIA6(dia[6]), .DIA7(dia[7]), .DIA8(dia[8]), .DIA9(dia[9]), .DIA10(dia[10]),
                    .DIA11(dia[11]), .DIA12(dia[12]), .DIA13(dia[13]), .DIA14(dia[14]), .DIA15(dia[15]),
                    .DIA16(dia[16]), .DIA17(dia[17]),
                    .DOA0(), .DOA1(), .DOA2(), .DOA3(), .DOA4(), .DOA5(), .DOA6(), .DOA7(), .DOA8(), .DOA9(),
                    .DOA10(), .DOA11(), .DOA12(), .DOA13(), .DOA14(), .DOA15(), .DOA16(), .DOA17(),
                    .CLKB(clk), .CEB(re), .OCEB(re), .WEB(1'b0), .RSTB(1'b0),
                    .CSB0(1'b0), .CSB1(1'b0), .CSB2(1'b0),
                    .ADB0(adb[0]), .ADB1(adb[1]), .ADB2(adb[2]), .ADB3(adb[3]), .ADB4(adb[4]), .ADB5(adb[5]),
                    .ADB6(adb[6]), .ADB7(adb[7]), .ADB8(adb[8]), .ADB9(adb[9]), .ADB10(adb[10]),
                    .ADB11(adb[11]), .ADB12(adb[12]), .ADB13(adb[13]),
                    .DIB0(1'b0), .DIB1(1'b0), .DIB2(1'b0), .DIB3(1'b0), .DIB4(1'b0), .DIB5(1'b0),
                    .DIB6(1'b0), .DIB7(1'b0), .DIB8(1'b0), .DIB9(1'b0), .DIB10(1'b0), .DIB11(1'b0),
                    .DIB12(1'b0), .DIB13(1'b0), .DIB14(1'b0), .DIB15(1'b0), .DIB16(1'b0), .DIB17(1'b0),
                    .DOB0(dob[0]), .DOB1(dob[1]), .DOB2(dob[2]), .DOB3(dob[3]), .DOB4(dob[4]), .DOB5(dob[5]),
                    .DOB6(dob[6]), .DOB7(dob[7]), .DOB8(dob[8]), .DOB9(dob[9]), .DOB10(dob[10]),
                    .DOB11(dob[11]), .DOB12(dob[12]), .DOB13(dob[13]), .DOB14(dob[14]), .DOB15(dob[15]),
                    .DOB16(dob[16]), .DOB17(dob[17])
                );
                assign qo[LO +: SW] = dob[SW-1:0];
`endif
            end else begin : g_infer
                (* no_rw_check *) reg [SW-1:0] mem [0:DEPTH-1];
                reg [SW-1:0] q;
`ifndef SYNTHESIS
                // Contents and q start at zero in simulation only (no X in Icarus). Synthesis cannot give a
                // block RAM's output an initial value; it would emulate one with a multiplexer on every
                // output bit. An ECP5 block RAM starts at zero anyway, and no user depends on it: every user
                // ignores or overwrites a word before its first row. (An init loop per slice also costs
                // Yosys minutes: B has 158 slices of 1,920 words.)
                integer k;
                initial begin
                    for (k = 0; k < DEPTH; k = k + 1) mem[k] = {SW{1'b0}};
                    q = {SW{1'b0}};
                end
`endif
                always @(posedge clk) if (we) mem[wa] <= wdata[LO +: SW];
`ifdef SYNTHESIS
                always @(posedge clk) if (re) q <= mem[ra];
`else
                always @(posedge clk)
                    if (re) q <= mem[ra] ^ {SW{we && (ra == wa)}};   // collision: garbage
`endif
                if (OUTREG >= 1) begin : g_q1
                    reg [SW-1:0] q1;   // the first output register, in the fabric
                    initial q1 = {SW{1'b0}};
                    always @(posedge clk) if (re) q1 <= q;
                    assign qo[LO +: SW] = q1;
                end else begin : g_q0
                    assign qo[LO +: SW] = q;
                end
            end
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
            initial rdata = {WIDTH{1'b0}};
            always @(posedge clk) if (re) rdata <= qo;
        end else begin : g_direct
            always @* rdata = qo;
        end
    endgenerate
endmodule
`default_nettype wire
