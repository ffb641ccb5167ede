// sbm_mind_shift: minDisparity as a shift of the right view. The cost compares the left prefiltered column
// at x with the right one at x - d for the lane offsets d = 0 .. NDISP-1; OpenCV compares it with x - minD - d.
// This stage hands the cost the right view's column of `mind` steps before (r at step t - mind), so that
// lane d evaluates disparity mind + d, and passes the left column through one register beside it.
//   q_l(t) = l(t),  q_r(t) = r(t - mind)   (both registered: one enabled clock of latency)
// A step is a column of a row, so within a row r(t - mind) is column x - mind. The first `mind` columns of a
// row receive the last columns of the row (or frame) before; they feed only column sums that no centre of
// OpenCV's valid region reads (its first valid column is minD + NDISP - 1 + BLOCK/2). The buffer starts as
// zeros, so no unknown value enters the datapath.
// Parameters:
//   WIDTH  bits of one column (one prefiltered pixel, or a window column of BLOCK of them)
//   MAXD   the largest minDisparity (build time); 0 leaves only the registers
//   MW     the width of mind
// Latency: 1 enabled clock. Throughput: one column per enabled clock. Storage: 2**ceil(log2(MAXD + 1)) x
// WIDTH bits of distributed RAM, read asynchronously at the write pointer minus mind.
`default_nettype none
module sbm_mind_shift #(
    parameter integer WIDTH = 7,
    parameter integer MAXD  = 0,
    parameter integer MW    = 8
) (
    input  wire             clk,
    input  wire             en,
    input  wire [MW-1:0]    mind,     // the step's minDisparity, 0 .. MAXD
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
            wire unused_mind = ^mind;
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
            wire [AW-1:0] rp = wp - mind[AW-1:0];
            always @(posedge clk) if (en) begin
                mem[wp] <= r;
                wp      <= wp + 1'b1;
                q_l     <= l;
                q_r     <= (mind == {MW{1'b0}}) ? r : mem[rp];
            end
        end
    endgenerate
endmodule
`default_nettype wire
