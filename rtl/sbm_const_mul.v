// sbm_const_mul: q = x * C for a constant C, in LUT adders (no DSP block, so no route to a fixed DSP site
// and no DSP delay on the path). The product is a sum of signed shifts of x, one per nonzero digit of C in
// canonical signed-digit form (sbm_pipeline.vh's sbm_csd: at most ceil((bits of C + 1) / 2) digits): the
// digits in 3 groups of G = ceil(ND / 3) consecutive digits, each group's sum registered (G - 1 adders in
// series), then the groups' sum registered (two adders in series). The sums are taken modulo 2**OUT_W,
// which holds x * C (OUT_W >= IN_W + bits of C).
// Latency: 2 enabled clocks (q is the product of the x presented 2 enabled clocks before). Throughput: one
// product per enabled clock. Cost: about ND + 2 adders of OUT_W bits and 4 OUT_W-bit registers.
`default_nettype none
module sbm_const_mul #(
    parameter integer IN_W  = 15,   // x's width, 1 .. 40
    parameter integer OUT_W = 25,   // the product's width, >= IN_W + bits of C
    parameter integer C     = 51    // the constant, 1 .. 2**20 (at most 9 nonzero digits)
) (
    input  wire             clk,
    input  wire             en,
    input  wire [IN_W-1:0]  x,
    output reg  [OUT_W-1:0] q
);
`include "sbm_pipeline.vh"
    function integer f_bits(input integer m);             // the bit width of m
        integer i;
        begin
            f_bits = 1;
            for (i = 0; i < 31; i = i + 1) if (m >= (1 << i)) f_bits = i + 1;
        end
    endfunction
    localparam [63:0]  CM = {32'd0, C[31:0]};
    localparam integer ND = sbm_csd_n(CM);
    localparam integer G  = (ND + 2) / 3;                    // digits per group
    generate
        `SBM_REQUIRE(g_bad_c, C >= 1 && C <= 1048576, "sbm_const_mul: C must be 1 .. 2**20")
        `SBM_REQUIRE(g_bad_w, IN_W >= 1 && IN_W <= 40 && OUT_W >= IN_W + f_bits(C) && OUT_W <= 64,
                     "sbm_const_mul: IN_W must be 1 .. 40, OUT_W IN_W + bits of C .. 64")
    endgenerate

    wire [OUT_W-1:0] xe = {{(OUT_W-IN_W){1'b0}}, x};

    // ---- stage 1: each group's sum of its digits' signed shifts of x
    reg [3*OUT_W-1:0] grp;
    genvar g, j;
    generate
        for (g = 0; g < 3; g = g + 1) begin : g_grp
            wire [3*OUT_W-1:0] term;
            for (j = 0; j < 3; j = j + 1) begin : g_term
                localparam integer K = g * G + j;                 // the digit's index
                if (j < G && K < ND) begin : g_digit
                    localparam integer DG = sbm_csd(CM, K);
                    wire [OUT_W-1:0] sh = xe << (DG / 2);
                    assign term[j*OUT_W +: OUT_W] = (DG % 2 != 0) ? {OUT_W{1'b0}} - sh : sh;
                end else begin : g_none
                    assign term[j*OUT_W +: OUT_W] = {OUT_W{1'b0}};
                end
            end
            always @(posedge clk) if (en)
                grp[g*OUT_W +: OUT_W] <= term[0 +: OUT_W] + term[OUT_W +: OUT_W] + term[2*OUT_W +: OUT_W];
        end
    endgenerate

    // ---- stage 2: the groups' sum
    always @(posedge clk) if (en) q <= grp[0 +: OUT_W] + grp[OUT_W +: OUT_W] + grp[2*OUT_W +: OUT_W];

`ifdef FORMAL
    // Properties (tb/formal/sbm_const_mul.sby, proved by k-induction): q is the product of the x presented
    // two enabled clocks before, for every x; the groups' sum is the product of the x one enabled clock
    // before (the stage's invariant that makes the proof inductive).
    reg [IN_W-1:0] f_x1, f_x2;
    reg [1:0]      f_full = 2'b00;
    always @(posedge clk) if (en) begin
        f_x1 <= x; f_x2 <= f_x1; f_full <= {f_full[0], 1'b1};
    end
    wire [OUT_W-1:0] f_p1 = {{(OUT_W-IN_W){1'b0}}, f_x1} * CM[OUT_W-1:0];
    wire [OUT_W-1:0] f_p2 = {{(OUT_W-IN_W){1'b0}}, f_x2} * CM[OUT_W-1:0];
    always @(*) begin
        if (f_full[0]) assert(grp[0 +: OUT_W] + grp[OUT_W +: OUT_W] + grp[2*OUT_W +: OUT_W] == f_p1);
        if (f_full[1]) assert(q == f_p2);
    end
    always @(posedge clk) cover(f_full[1] && q == f_p2 && f_x2 == {IN_W{1'b1}});
`endif
endmodule
`default_nettype wire
