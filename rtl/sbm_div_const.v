// sbm_div_const: q = floor(x / DIV) for a constant DIV, exact for every x < 2**XW, in LUT adders (no DSP
// block, so no route to a fixed DSP site and no DSP delay on the path).
//   DIV = DO * 2**T with DO odd: x >> T, then the odd part by a multiply with M = ceil(2**S / DO) and a
//   shift by S, S the smallest shift that is exact for all x >> T < 2**(XW - T): with e = M DO - 2**S,
//   x M / 2**S = x / DO + x e / (DO 2**S), which stays below the next integer when x e < 2**S.
//   The multiply is a sum of signed shifts of x, one per nonzero digit of M in canonical signed-digit form
//   (sbm_pipeline.vh's sbm_csd; at most ceil(MW / 2) + 1 digits): the digits in 4 groups of
//   G = ceil(ND / 4) consecutive digits, each group's sum registered (G - 1 adders in series; one adder for ND <= 8), then two pair sums, then the
//   last sum with its shift. The sums are taken modulo 2**RW, which holds x M.
// For the uniqueness threshold of sbm_decide (DIV = 100): x < 2**22 (SW = 14) gives T = 2, S = 24,
// M = 671089, 7 digits; x < 2**25 (SW = 17) gives 9 digits, then a group has two adders in series.
// Latency: 3 enabled clocks (q shows the x presented 3 enabled clocks before). Throughput: one x per
// enabled clock. Cost: about 7 adders of RW bits and their registers, RW = XW - T + MW + 1.
`default_nettype none
module sbm_div_const #(
    parameter integer XW  = 22,   // dividend width, 2 .. 40
    parameter integer QW  = 16,   // quotient width: the low QW bits of floor(x / DIV) (all of it when
                                  // QW >= XW - log2(DIV))
    parameter integer DIV = 100   // the divisor, 1 .. 2**16
) (
    input  wire          clk,
    input  wire          en,
    input  wire [XW-1:0] x,
    output reg  [QW-1:0] q
);
`include "sbm_pipeline.vh"
    // ---- the constants, at elaboration
    function integer f_twos(input integer d);             // T: the power of two in d
        integer t, v;
        begin
            t = 0; v = d;
            while (v > 0 && v % 2 == 0) begin v = v / 2; t = t + 1; end
            f_twos = t;
        end
    endfunction
    function integer f_shift(input integer xw, input integer d);   // S for x < 2**xw, odd divisor d
        reg [63:0] p, m, e, dd;
        integer s;
        begin
            f_shift = -1; dd = {32'd0, d};
            for (s = 0; s < 62 && f_shift < 0; s = s + 1) begin
                p = 64'd1 << s;
                m = (p + dd - 1) / dd;
                e = m * dd - p;
                if ((e << xw) <= p) f_shift = s;
            end
        end
    endfunction
    function [63:0] f_mult(input integer s, input integer d);      // M = ceil(2**S / d)
        reg [63:0] dd;
        begin
            dd = {32'd0, d};
            f_mult = ((64'd1 << s) + dd - 1) / dd;
        end
    endfunction
    function integer f_bits(input [63:0] m);              // the bit width of m
        integer i;
        begin
            f_bits = 1;
            for (i = 0; i < 64; i = i + 1) if (m[i]) f_bits = i + 1;
        end
    endfunction

    localparam integer T    = f_twos(DIV);
    localparam integer DO   = DIV >> T;
    localparam integer XO   = (XW > T) ? XW - T : 1;          // the width of x >> T
    localparam integer S    = f_shift(XO, DO);
    localparam [63:0]  M    = f_mult(S, DO);
    localparam integer MW   = f_bits(M);
    localparam integer ND   = sbm_csd_n(M);
    localparam integer G    = (ND + 3) / 4;                   // digits per group
    localparam integer RW   = XO + MW + 1;
    generate
        `SBM_REQUIRE(g_bad_div, DIV >= 1 && DIV <= 65536, "sbm_div_const: DIV must be 1 .. 65536")
        `SBM_REQUIRE(g_bad_xw, XW >= 2 && XW <= 40 && XW > T, "sbm_div_const: XW must be 2 .. 40 and above log2 of DIV's power of two")
        `SBM_REQUIRE(g_bad_s, S >= 0 && S + XO + 1 < 64, "sbm_div_const: no shift found")
        `SBM_REQUIRE(g_bad_g, G <= 3, "sbm_div_const: the multiplier's digits exceed 12")
    endgenerate

    /* verilator lint_off UNUSEDSIGNAL */       // (x's low T bits: the power of two)
    wire [XW-1:0] x_all = x;
    /* verilator lint_on UNUSEDSIGNAL */
    wire [RW-1:0] xe = {{(RW-XO){1'b0}}, x_all[XW-1 -: XO]};

    // ---- stage 1: each group's sum of its digits' signed shifts of x
    reg [4*RW-1:0] grp;
    genvar g, j;
    generate
        for (g = 0; g < 4; g = g + 1) begin : g_grp
            wire [3*RW-1:0] term;
            for (j = 0; j < 3; j = j + 1) begin : g_term
                localparam integer K = g * G + j;                 // the digit's index
                if (j < G && K < ND) begin : g_digit
                    localparam integer DG = sbm_csd(M, K);
                    wire [RW-1:0] sh = xe << (DG / 2);
                    assign term[j*RW +: RW] = (DG % 2 != 0) ? {RW{1'b0}} - sh : sh;
                end else begin : g_none
                    assign term[j*RW +: RW] = {RW{1'b0}};
                end
            end
            always @(posedge clk) if (en)
                grp[g*RW +: RW] <= term[0 +: RW] + term[RW +: RW] + term[2*RW +: RW];
        end
    endgenerate

    // ---- stage 2: the pair sums; stage 3: their sum, shifted
    reg [RW-1:0] pr0, pr1;
    always @(posedge clk) if (en) begin
        pr0 <= grp[0 +: RW] + grp[RW +: RW];
        pr1 <= grp[2*RW +: RW] + grp[3*RW +: RW];
    end
    /* verilator lint_off UNUSEDSIGNAL */       // (the fraction below bit S; bits above the quotient)
    wire [RW-1:0] prod = pr0 + pr1;
    wire [RW+QW-1:0] prod_e = {{QW{1'b0}}, prod};
    /* verilator lint_on UNUSEDSIGNAL */
    always @(posedge clk) if (en) q <= prod_e[S +: QW];
endmodule
`default_nettype wire
