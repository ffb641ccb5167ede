// sbm_mind_shift: minDisparity as a shift of one view. The cost compares the left prefiltered column at
// datapath position p with the right one at p - d for the lane offsets d = 0 .. NDISP-1; OpenCV compares
// left column x with right column x - minD - d.
//   minD >= 0: the right view is delayed by minD (q_r(t) = r(t - minD), q_l(t) = l(t)): p = x, and lane d
//              evaluates disparity minD + d. The first minD columns of a row receive the last columns of
//              the row (or frame) before; they feed only column sums that no centre of OpenCV's valid region
//              reads (its first valid column is minD + NDISP - 1 + BLOCK/2). The border datapath (the
//              left-right check) freezes and captures the right view itself (sbm_cost_inc).
//   minD < 0:  the left view is delayed by m = -minD (q_l(t) = l(t - m), q_r(t) = r(t)): p = x + m, and
//              lane d evaluates disparity minD + d. The positions before column m of the row take the left
//              view's column 0, as OpenCV's window reads it left of the frame (lcl: the step's column c is
//              below m; lc0: c = 0, whose pixel is also kept for the columns after it).
// shift and neg are settings of a frame: they may change only while no column that reads them is here (the
// core changes them while the datapath is drained, three clocks after a start step whose column arrives
// SBM_LAT_WIN steps later). The read pointer wp - shift and the test shift != 0 are registered every clock
// (a clock behind shift), so the RAM's read address starts at a flip-flop, not at a subtraction.
// Both outputs are registered: one enabled clock of latency. One buffer serves both ways (its input is the view
// that is delayed). The buffer starts as zeros, so no unknown value enters the datapath.
// Parameters:
//   WIDTH  bits of one column (one prefiltered pixel, or a window column of BLOCK of them)
//   MAXD   the largest shift, max(MIN_DISP_MAX, -MIN_DISP_MIN) (build time); 0 leaves only the registers
//   NEG    1: negative minDisparity is built in (MIN_DISP_MIN < 0): the left view's way and its clamp
// Latency: 1 enabled clock. Throughput: one column per enabled clock. Storage: 2**ceil(log2(MAXD + 1)) x
// WIDTH bits of distributed RAM, read asynchronously at the write pointer minus the shift.
`default_nettype none
module sbm_mind_shift #(
    parameter integer WIDTH = 7,
    parameter integer MAXD  = 0,
    parameter integer NEG   = 0
) (
    input  wire             clk,
    input  wire             en,
    input  wire             neg,      // minD < 0: the left view is delayed (NEG = 1 only)
    input  wire [7:0]       shift,    // |minD|, 0 .. MAXD
    input  wire             lcl,      // the step's column lies below |minD| (minD < 0: the left clamps)
    input  wire             lc0,      // the step's column is the row's column 0
    input  wire [WIDTH-1:0] l,
    input  wire [WIDTH-1:0] r,
    output reg  [WIDTH-1:0] q_l,
    output reg  [WIDTH-1:0] q_r
);
    initial begin q_l = {WIDTH{1'b0}}; q_r = {WIDTH{1'b0}}; end
    generate
        if (MAXD == 0) begin : g_none
            always @(posedge clk) if (en) begin q_l <= l; q_r <= r; end
            /* verilator lint_off UNUSEDSIGNAL */
            wire unused_shift = ^shift ^ neg ^ lcl ^ lc0;
            /* verilator lint_on UNUSEDSIGNAL */
        end else begin : g_shift
            localparam integer AW = (MAXD < 2) ? 1 : $clog2(MAXD + 1);
            localparam integer DEPTH = 1 << AW;
            reg [WIDTH-1:0] mem [0:DEPTH-1];
            reg [AW-1:0]    wp;
            integer i;
            initial begin
                wp = {AW{1'b0}};
                for (i = 0; i < DEPTH; i = i + 1) mem[i] = {WIDTH{1'b0}};
            end
            reg  [AW-1:0]    rp;                 // wp - shift, for the step at wp
            reg              nz;                 // shift != 0
            initial begin rp = {AW{1'b0}}; nz = 1'b0; end
            always @(posedge clk) begin
                rp <= (en ? wp + 1'b1 : wp) - shift[AW-1:0];
                nz <= (shift != 8'd0);
            end
            wire             ln = (NEG != 0) && neg;       // the left view is the delayed one
            wire [WIDTH-1:0] delayed = nz ? mem[rp] : (ln ? l : r);
            always @(posedge clk) if (en) begin
                mem[wp] <= ln ? l : r;
                wp      <= wp + 1'b1;
                q_r     <= ln ? r : delayed;
            end
            if (NEG != 0) begin : g_left
                reg [WIDTH-1:0] col0;             // the row's left column 0 (the clamp left of the frame)
                initial col0 = {WIDTH{1'b0}};
                always @(posedge clk) if (en) begin
                    if (lc0) col0 <= l;
                    q_l <= !ln ? l : !lcl ? delayed : lc0 ? l : col0;
                end
            end else begin : g_right_only
                always @(posedge clk) if (en) q_l <= l;
                /* verilator lint_off UNUSEDSIGNAL */
                wire unused_left = neg ^ lcl ^ lc0;
                /* verilator lint_on UNUSEDSIGNAL */
            end
            if (AW < 8) begin : g_hi
                /* verilator lint_off UNUSEDSIGNAL */
                wire unused_hi = ^shift[7:AW];
                /* verilator lint_on UNUSEDSIGNAL */
            end
        end
    endgenerate
endmodule
`default_nettype wire
