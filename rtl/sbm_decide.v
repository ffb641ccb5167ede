// sbm_decide: from the SAD vector of one pixel to its disparity, with OpenCV StereoBM's rules:
//   winner     minimum SAD, ties to the largest disparity (sbm_argmin)
//   texture    invalid if tex < cfg_tex (PREFILTER = 1 only)
//   uniqueness invalid if some D with |D - best| >= 2 has SAD(D) <= minsad + floor(minsad * uR / 100)
//              (uR = 0: off); floor(x / 100) by sbm_div_const (a constant multiply in LUT adders); the SAD
//              vector waits in LUT RAM (sbm_lut_delay) for the threshold, then every SAD is compared
//              with it in its own lane (sbm_uniq), so the argmin tree carries no far minimum
//   sub-pixel  (SUBPIXEL = 1, 0 < best < NDISP-1) q = trunc((p - n) * 256 / den), den = 2 (max(p, n) - c),
//              computed as sign * floor(|p - n| * 128 / (max(p, n) - c)) by an 8-stage restoring divider;
//              out = (best * 256 + q + 15) >> 4; otherwise out = 16 * best
//   invalid    -16
// Output: int16 disparity in 1/16 pixel, and beside it the winning SAD (the left-right check's claims). Latency: sbm_pipeline.vh's sbm_lat_d: LA + 16 enabled clocks,
// LA = sbm_lat_argmin, the argmin tree's (a second register on each level above the lane groups, its first
// level in two clocks).
`default_nettype none
module sbm_decide #(
    parameter integer NDISP     = 64,
    parameter integer SW        = 14,
    parameter integer TW        = 13,
    parameter integer IW        = 6,
    parameter integer PREFILTER = 1,
    parameter integer SUBPIXEL  = 1,
    parameter integer LG        = 8
) (
    input  wire               clk,
    input  wire [3 * ((NDISP + LG - 1) / LG) + 3:0] en,   // copies of one enable (sbm_pipeline.vh, sbm_en_dec_*): en[g] for the SADs
                                                // g*LG.. and their part of the tree, en[NG ..] for the tree's
                                                // nodes above the groups (sbm_argmin), en[2 * NG ..] four for
                                                // the rest (two for the texture's delay line, one for D0 to
                                                // D2d, one for the divider and the output), en[2 * NG + 4 + g]
                                                // for group g's SAD delay line and uniqueness lanes
    input  wire [NDISP*SW-1:0] sad,
    input  wire [TW-1:0]      tex,            // with sad
    input  wire [15:0]        cfg_tex,        // LA + 2 enabled clocks after sad (with the tree's result, at
    input  wire [7:0]         cfg_uniq,       // D1's input): the caller's delay line carries them that far
    output reg  [15:0]        disp,
    output reg                disp_ok,        // with disp: disp != -16, a register of its own (the left-right
                                              // check gates its 64 claim decodes with it: no compare of disp)
    output wire [15:0]        cost            // with disp: the winner's SAD as OpenCV's int16 (its low 16 bits)
);
`include "sbm_pipeline.vh"
    localparam integer LA = sbm_lat_argmin(NDISP);     // sbm_argmin, HOP = 1, SPLIT = 1
    localparam integer NG = sbm_ng(NDISP);
    generate
        `SBM_REQUIRE(g_bad_lg, LG == SBM_LG, "sbm_decide: LG must be sbm_pipeline.vh's SBM_LG")
    endgenerate
    wire ec = en[sbm_en_dec_ctl(NDISP)];     // D0 .. D2d + 1
    wire ed = en[sbm_en_dec_out(NDISP)];     // the divider, the output, the uniqueness test's last OR
    localparam integer LAST_I = NDISP - 1;
    localparam [IW-1:0] LAST = LAST_I[IW-1:0];

    // ---- argmin, with the side-band delayed alongside
    wire [SW-1:0] minsad_t, prev_t, next_t;
    wire [IW-1:0] best_t;
    /* verilator lint_off UNUSEDSIGNAL */
    wire [SW-1:0] far_t;          // FAR = 0: no far minimum (sbm_uniq below)
    wire          farnone_t;
    /* verilator lint_on UNUSEDSIGNAL */
    // The SAD vector registered at the tree's input: the cost lanes that drive it are spread over the die,
    // and this register lets the first tree level sit together (a route, then the first level's compares;
    // the tree registers them and its inputs again before their multiplexers, SPLIT = 1).
    reg [NDISP*SW-1:0] sad_r;
    integer n;
    always @(posedge clk)
        for (n = 0; n < NDISP; n = n + 1)
            if (en[sbm_en_dec_group(n / LG)]) sad_r[n*SW +: SW] <= sad[n*SW +: SW];
    sbm_argmin #(.N(NDISP), .W(SW), .IW(IW), .LG(LG), .NEN(sbm_en_dec_tree_n(NDISP)), .HOP(1), .FAR(0), .SPLIT(1)) u_min (
        .clk(clk), .en(en[sbm_en_dec_tree_n(NDISP)-1:0]), .in(sad_r), .min_val(minsad_t), .min_idx(best_t), .min_prev(prev_t),
        .min_next(next_t), .far_min(far_t), .far_none(farnone_t));
    wire [TW-1:0]       tex0;
    sbm_delay #(.WIDTH(TW), .LAT(LA + 2), .NEN(2)) u_dly (
        .clk(clk), .en(en[sbm_en_dec_tex(NDISP) +: 2]), .d(tex), .q(tex0));
    // ---- D0: the tree's result registered once more, so that the product's logic is fed by flip-flops
    // that can sit beside it, not by the tree's root across the die
    reg [SW-1:0] minsad0;
    reg [IW-1:0] best0;
    reg [SW-1:0] prev0, next0;    // SAD(best - 1), SAD(best + 1) (the winner's own at either end)
    // the product's own copy of minsad, not merged with minsad0, whose subtractions and compares would pull
    // it toward them: both processes carry `keep` (Yosys merges a kept flip-flop with an equal one that is
    // not kept)
    reg [SW-1:0] minsad0_m;
    (* keep *) always @(posedge clk) if (ec) minsad0_m <= minsad_t;
    (* keep *) always @(posedge clk) if (ec) minsad0 <= minsad_t;
    always @(posedge clk) if (ec) begin
        best0   <= best_t;
        prev0   <= prev_t;
        next0   <= next_t;
    end
    // The uniqueness test (sbm_uniq) compares the SAD vector, delayed to meet the threshold (thr2, D2d +
    // 1), with it: LA + 8 enabled clocks from the cost's SADs (LA + 7 from sad_r), in LUT RAM. The delay takes
    // the cost's outputs, not sad_r, so that the tree's input register has the tree as its only load (and
    // is not pulled toward the uniqueness lanes). OpenCV breaks on the first D with SAD(D) <= thr; any such
    // D fails the pixel.

    // ---- D1: neighbours, texture check, and the product minsad * uR in LUTs over two stages (D1, D1p): a
    // DSP block here sat at a site up to 51 tiles from both its operand register and the four DSP blocks
    // behind it (the worst path of A and A-norm-all from 8c05fa5 to 660be1a). D1: four partial products of
    // two bits of uR each, q_k = minsad * uR[2k+1:2k], each a gated sum on one carry chain.
    reg [SW-1:0]       minsad1, p1, n1;
    reg [SW-1:0]       pm1, nm1;      // SAD(best -+ 1) - minsad (>= 0: minsad is the minimum)
    reg                pz1, nz1;      // SAD(best -+ 1) == minsad
    reg [IW-1:0]       best1;
    reg                inside1, texfail1, uon1;
    reg [4*(SW+2)-1:0] qu1;           // {q3, q2, q1, q0}
    integer k;
    always @(posedge clk) if (ec)
        for (k = 0; k < 4; k = k + 1)
            qu1[k*(SW+2) +: SW+2] <= {2'd0, minsad0_m & {SW{cfg_uniq[2*k]}}}
                                     + {1'd0, minsad0_m & {SW{cfg_uniq[2*k+1]}}, 1'd0};
    always @(posedge clk) if (ec) begin
        minsad1  <= minsad0;
        best1    <= best0;
        p1       <= prev0;
        n1       <= next0;
        pm1      <= prev0 - minsad0;
        nm1      <= next0 - minsad0;
        pz1      <= (prev0 == minsad0);
        nz1      <= (next0 == minsad0);
        inside1  <= (best0 != {IW{1'b0}}) && (best0 != LAST);
        texfail1 <= (PREFILTER != 0) && ({{(16-TW){1'b0}}, tex0} < cfg_tex);
        uon1     <= (cfg_uniq != 8'd0);
    end

    // ---- D1p: prod1 = q0 + 4 q1 + 16 q2 + 64 q3 (two sums side by side, then theirs). From here the
    // product's path runs one enabled clock behind its side band: floor(prod1 / 100) takes sbm_div_const's
    // 3 enabled clocks (D2a + 1 .. D2c + 1), then the threshold's sum (D2d + 1).
    wire [SW+4:0] qs_lo = {3'd0, qu1[0 +: SW+2]} + {1'd0, qu1[SW+2 +: SW+2], 2'd0};
    wire [SW+4:0] qs_hi = {3'd0, qu1[2*(SW+2) +: SW+2]} + {1'd0, qu1[3*(SW+2) +: SW+2], 2'd0};
    /* verilator lint_off UNUSEDSIGNAL */
    wire [SW+8:0] prod1_s = {4'd0, qs_lo} + {qs_hi, 4'd0};   // < 2^(SW+8): its top bit is 0
    /* verilator lint_on UNUSEDSIGNAL */
    reg [SW+7:0] prod1;
    always @(posedge clk) if (ec) prod1 <= prod1_s[SW+7:0];

    // ---- D2a: the side band and the sub-pixel operands
    reg [SW-1:0]       minsad1a;
    reg [IW-1:0]       best1a;
    reg                inside1a, texfail1a, uon1a, neg1a, bzero1a;
    reg [SW-1:0]       a1a, b1a;
    wire           pgt = (p1 > n1);   // then max(p, n) - c = pm1 (one compare picks, no subtraction after it)
    always @(posedge clk) if (ec) begin
        minsad1a  <= minsad1;
        best1a    <= best1;
        inside1a  <= inside1;
        texfail1a <= texfail1;
        uon1a     <= uon1;
        neg1a     <= p1 < n1;
        a1a       <= (p1 > n1) ? p1 - n1 : n1 - p1;
        b1a       <= pgt ? pm1 : nm1;
        bzero1a   <= pgt ? pz1 : nz1;
    end

    // The side band of D2a travels on delay lines: the minimum and the winner to D2c + 1 (the threshold's
    // sum, the uniqueness test's winner), the flags and the sub-pixel operands to D2d.
    wire [SW-1:0]      minsad1b;
    wire [IW-1:0]      best1b;
    wire [IW-1:0]      best2;
    wire               inside2, texfail2, uon2, neg2, bzero2;
    wire [SW-1:0]      a2, b2;
    sbm_delay #(.WIDTH(SW + IW), .LAT(3)) u_dmin (
        .clk(clk), .en(ec), .d({minsad1a, best1a}), .q({minsad1b, best1b}));
    sbm_delay #(.WIDTH(IW + 5 + 2 * SW), .LAT(3)) u_dside (
        .clk(clk), .en(ec), .d({best1a, inside1a, texfail1a, uon1a, neg1a, bzero1a, a1a, b1a}),
        .q({best2, inside2, texfail2, uon2, neg2, bzero2, a2, b2}));

    // the winner's SAD to the output, beside the disparity: D2a's, 3 + 8 + 1 enabled clocks (the side band's
    // line, the divider's stages, the output register); unused and removed without the left-right check
    localparam integer CSW = (SW < 16) ? SW : 16;
    wire [CSW-1:0] cost_d;
    sbm_delay #(.WIDTH(CSW), .LAT(12)) u_dcost (.clk(clk), .en(ed), .d(minsad1a[CSW-1:0]), .q(cost_d));
    assign cost = {{(16-CSW){1'b0}}, cost_d};

    // ---- D2a + 1 .. D2c + 1: floor(prod1 / 100) in LUT adders (sbm_div_const: no DSP block, whose fixed
    // sites and delay put the four constant-multiply DSP blocks of ffe8238 within 0.7 ns of the clock)
    wire [SW+1:0]      frac1b;
    sbm_div_const #(.XW(SW + 8), .QW(SW + 2), .DIV(100)) u_div100 (
        .clk(clk), .en(ec), .x(prod1), .q(frac1b));

    // ---- D2d (+ 1): uniqueness threshold, as NT kept copies (each toward its lane groups of sbm_uniq, so
    // that no register drives all groups' threshold registers across the die)
    localparam integer NT = (NG < 4) ? NG : 4;
    wire [NT*(SW+2)-1:0] thr2;
    genvar t;
    generate
        for (t = 0; t < NT; t = t + 1) begin : g_thr
            reg [SW+1:0] r;
            (* keep *) always @(posedge clk) if (ec) r <= {2'b0, minsad1b} + frac1b;
            assign thr2[t*(SW+2) +: SW+2] = r;
        end
    endgenerate

    // ---- the uniqueness test: some D at least two steps from the winner has SAD(D) <= thr; uniqfail
    // comes 4 enabled clocks after thr2, with divider stage 4 (read by stage 5)
    wire [NDISP*SW-1:0] sad_d;
    genvar g;
    generate
        for (g = 0; g < NG; g = g + 1) begin : g_sdly
            localparam integer NL = (NDISP - g * LG < LG) ? NDISP - g * LG : LG;
            sbm_lut_delay #(.WIDTH(NL * SW), .LAT(LA + 8)) u_sdly (
                .clk(clk), .en(en[sbm_en_dec_uniq(NDISP, g)]), .d(sad[g*LG*SW +: NL*SW]), .q(sad_d[g*LG*SW +: NL*SW]));
        end
    endgenerate
    wire uniqfail;
    sbm_uniq #(.N(NDISP), .W(SW), .TW(SW + 2), .IW(IW), .LG(LG), .NT(NT)) u_uniq (
        .clk(clk), .en({ed, en[sbm_en_dec_uniq(NDISP, 0) +: NG]}), .idx(best1b), .in(sad_d), .thr(thr2), .fail(uniqfail));

    // ---- D3: divider stage 0 (quotient bit 7)

    // Divider pipeline: stage k holds the remainder r < b and quotient bits 7 .. 7-k, shifted in at the
    // bottom (dq[k][k:0]; a bit set in place would map to a synchronous set driven by the compare).
    reg [SW-1:0] dr   [0:7];
    reg [SW-1:0] db   [0:7];
    reg [7:0]    dq   [0:7];
    reg [IW-1:0] dbest[0:7];
    reg          dinv [0:7];
    reg          dsub [0:7];
    reg          dneg [0:7];
    reg          dun  [0:4];      // uniqueness on, to stage 4
    integer st;
    always @(posedge clk) if (ed) begin
        // stage 0: q7 = (a >= b); the quotient is at most 128 since a <= b
        dr[0]    <= (a2 >= b2) ? a2 - b2 : a2;
        dq[0]    <= {7'd0, (a2 >= b2) && !bzero2};
        db[0]    <= b2;
        dbest[0] <= best2;
        dinv[0]  <= texfail2;
        dun[0]   <= uon2;
        dsub[0]  <= (SUBPIXEL != 0) && inside2 && !bzero2;
        dneg[0]  <= neg2;
        for (st = 1; st < 8; st = st + 1) begin
            if ({dr[st-1], 1'b0} >= {1'b0, db[st-1]}) begin
                dr[st] <= {dr[st-1][SW-2:0], 1'b0} - db[st-1];
                dq[st] <= {dq[st-1][6:0], 1'b1};
            end else begin
                dr[st] <= {dr[st-1][SW-2:0], 1'b0};
                dq[st] <= {dq[st-1][6:0], 1'b0};
            end
            db[st]    <= db[st-1];
            dbest[st] <= dbest[st-1];
            dinv[st]  <= (st == 5) ? (dinv[4] || (dun[4] && uniqfail)) : dinv[st-1];
            if (st < 5) dun[st] <= dun[st-1];
            dsub[st]  <= dsub[st-1];
            dneg[st]  <= dneg[st-1];
        end
    end

    // ---- output: (best * 256 + q + 15) >> 4, or 16 * best, or -16. With q <= 128 the low byte q + 15
    // never carries; 15 - q borrows one from best when q > 15 (best >= 1 then: the sub-pixel step needs an
    // inside best). So the result is {best or best - 1, the low byte's high nibble}: one 8-bit sum beside a
    // decrement, then a multiplexer (no adder across best's bits behind the low byte's).
    /* verilator lint_off UNUSEDSIGNAL */
    wire [7:0]    low    = dneg[7] ? 8'd15 - dq[7] : dq[7] + 8'd15;   // (>> 4 drops low[3:0])
    /* verilator lint_on UNUSEDSIGNAL */
    wire          borrow = dneg[7] && dq[7][7:4] != 4'd0;
    wire [IW-1:0] hi     = borrow ? dbest[7] - 1'b1 : dbest[7];
    always @(posedge clk) if (ed) begin
        disp_ok <= !dinv[7];
        if (dinv[7])      disp <= 16'hFFF0;
        else if (dsub[7]) disp <= {{(16-(IW+4)){1'b0}}, hi, low[7:4]};
        else              disp <= {{(16-(IW+4)){1'b0}}, dbest[7], 4'd0};
    end
endmodule
`default_nettype wire
