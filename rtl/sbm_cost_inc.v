// sbm_cost_inc: the SAD cost of every disparity and the texture sum, computed incrementally: the same
// outputs as sbm_cost for the windows of valid centres, with two absolute differences per disparity and
// clock instead of BLOCK, and the column sums kept in block RAM.
//   column sum  C_d(x) of the rows newest-BLOCK+1 .. newest, one per column address, in one RAM per group
//               of LG lanes (words of LG x CW bits) and one for the texture column sum, updated once per row:
//               C_d(x) += |Lnew(x) - Rnew(x-d)| - |Lold(x) - Rold(x-d)|   (init: C_d = the new term;
//               sub = 0: nothing dropped), in modular CW-bit arithmetic, exact once BLOCK rows are in
//   window sum  S_d = sum of the last BLOCK column sums, a running sum restarted at column 0 (address 1):
//               S_d += C_d(x) - C_d(x - BLOCK), the last BLOCK column sums in a small LUT-RAM ring
//   sad[d] = S_d, tex = the same sums over |Lp - cap| of the left view.
// Column sums of columns x < d (no right pixel) enter the window sum as 0, so nothing undefined ever does.
// Borders (BR = BLOCK/2, the left-right check's border centres, as OpenCV's matcher reads them): the caller
// hands the right view BR - 1 columns ahead of the left (rnew_in, rold_in at position x + BR - 1 with the
// left's column x), and each lane keeps the right pixel it compares in a register of its own: it follows
// the row while trk (maxD < x < W + minD), captures the pixel of column maxD at cpt (x = maxD - BR + 1: the
// columns left of maxD read the right view's column maxD - d) and holds it otherwise (past W + minD the
// right view's window stops at column W - 1 - d). No lane is masked then: every column a border centre
// reads has its right pixel. BR = 0: the lanes read the right view's shift register as it moves.
// The step at address xa carries column xa - 1 (column W - 1 at xa = 0, after the row's last address).
// Enables: en is 2 * NG + 1 copies of one enable (sbm_pipeline.vh, sbm_en_cost_*), NG = ceil(NDISP / LG): en[g] clocks stages 1-3 of lanes
// g*LG .. g*LG+LG-1 (their registers, their share of the column-sum RAM and its addresses), en[NG + 1 + g]
// their stages 4-5 (the rings, the window sums and their flags), en[NG] the shared registers and the
// texture sum, so that no enable register drives every lane across the die, nor all of one group's.
// Distribution: the inputs come from one place (the window, the row history) and reach every lane group
// over the die; they are registered first once per range of lane groups (NQ = min(4, NG) ranges) and once
// for the shared registers, so the route to a group is two flip-flop hops; each group then derives its
// flags (restart, drop, first column) from its own copies, so no single register drives every lane.
// Latency: sbm_lat_c(1, BLOCK) enabled clocks (sbm_pipeline.vh) from (lnew, rnew, lold, rold) to sad/tex; xe_in, the column address, comes two
// enabled clocks before them. Each group's column-sum RAM takes its addresses from the group's own
// registers (sbm_sdp_ram AREG = 0): a register per RAM slice adds wires that the router must bring to every
// block RAM of the group (docs/timing-history.md has the measurements behind this choice).
// Throughput: one column per enabled clock; a column address is read (output registered) 3 enabled clocks
// before it is written back (4 for BLOCK >= 5, through two output registers), so rows need >= 4 columns
// (>= 5; the core requires BLOCK + 1).
`default_nettype none
module sbm_cost_inc #(
    parameter integer MAX_WIDTH = 640,
    parameter integer XW        = 10,
    parameter integer NDISP     = 64,
    parameter integer BLOCK     = 9,
    parameter integer PW        = 7,
    parameter integer CW        = 11,   // column-sum width
    parameter integer SW        = 14,   // window-sum width
    parameter integer TW        = 13,   // texture-sum width
    parameter integer LG        = 8,    // lanes per enable copy
    parameter integer BR        = 0     // border radius: 0, or BLOCK/2 with the left-right check (above)
) (
    input  wire                clk,
    input  wire [2 * ((NDISP + LG - 1) / LG):0] en,   // copies of the step enable (see above)
    input  wire [XW-1:0]       xe_in,   // the step's column address, two enabled clocks ahead
    input  wire                init_in, // the column sums start with this row
    input  wire                sub_in,  // drop the old row (lold, rold) from the column sums
    input  wire [PW-1:0]       lnew_in,
    input  wire [PW-1:0]       rnew_in,
    input  wire [PW-1:0]       lold_in,
    input  wire [PW-1:0]       rold_in,
    input  wire [5:0]          cap_in,
    input  wire                trk_nx_in,  // BR > 0: trk and cpt (above) of the column that follows lnew_in's
    input  wire                cpt_nx_in,  // (one enabled clock ahead of it)
    output wire [NDISP*SW-1:0] sad,
    output wire [TW-1:0]       tex
);
`include "sbm_pipeline.vh"
    localparam integer NG  = sbm_ng(NDISP);
    generate
        `SBM_REQUIRE(g_bad_lg, LG == SBM_LG, "sbm_cost_inc: LG must be sbm_pipeline.vh's SBM_LG")
    endgenerate
    localparam integer TCW = $clog2(BLOCK * 63 + 1);   // texture column-sum width
    localparam integer RA  = (BLOCK <= 2) ? 1 : $clog2(BLOCK);
    localparam integer BLOCK_M1 = BLOCK - 1;
    localparam [RA-1:0] RING_LAST = BLOCK_M1[RA-1:0];
    localparam [XW-1:0] X_BLOCK = BLOCK[XW-1:0];
    localparam [XW-1:0] X_ONE = 1;
    // For BLOCK >= 5 (rows of at least 6 columns) the column sums are read one step earlier, through two
    // output registers (a block RAM's 4.3 ns clock-to-output then ends at a register beside it), so a column
    // is read 4 enabled clocks before it is written back. BLOCK 3 allows rows of 4 columns: it keeps one
    // output register and reads 3 clocks before.
    localparam integer OUTREG = (BLOCK >= 5) ? 2 : 1;
    wire ec = en[sbm_en_cost_shared(NDISP)];   // the shared registers' copy
    localparam integer NQ = (NG < 4) ? NG : 4;

    function [PW-1:0] absdiff(input [PW-1:0] a, input [PW-1:0] b);
        absdiff = (a > b) ? a - b : b - a;
    endfunction

    // ---- stage D: the inputs registered once per range of groups (copy q < NQ, on the enable of the range's
    // first group) and once for the shared registers (copy NQ); `keep` stops the synthesis merging them
    wire [(NQ+1)*XW-1:0] xe_q;
    wire [(NQ+1)*PW-1:0] ln_q, lo_q;
    wire [NQ:0]          in_q, sb_q, tk_q, cp_q;
    reg  [PW-1:0]        rnew_d, rold_d;
    reg  [5:0]           cap_d;
    genvar q;
    generate
        for (q = 0; q <= NQ; q = q + 1) begin : g_dist
            wire e = en[(q < NQ) ? sbm_en_cost_front(q * NG / NQ) : sbm_en_cost_shared(NDISP)];
            reg [XW-1:0] xe_c;
            reg [PW-1:0] ln_c, lo_c;
            reg          in_c, sb_c;
            (* keep *) always @(posedge clk) if (e) begin
                xe_c <= xe_in; ln_c <= lnew_in; lo_c <= lold_in; in_c <= init_in; sb_c <= sub_in;
            end
            if (BR > 0) begin : g_lrf
                reg tk_c, cp_c;
                (* keep *) always @(posedge clk) if (e) begin tk_c <= trk_nx_in; cp_c <= cpt_nx_in; end
                assign tk_q[q] = tk_c;
                assign cp_q[q] = cp_c;
            end else begin : g_no_lrf
                assign tk_q[q] = 1'b0;
                assign cp_q[q] = 1'b0;
            end
            assign xe_q[q*XW +: XW] = xe_c;
            assign ln_q[q*PW +: PW] = ln_c;
            assign lo_q[q*PW +: PW] = lo_c;
            assign in_q[q] = in_c;
            assign sb_q[q] = sb_c;
        end
        if (BR == 0) begin : g_no_borders
            /* verilator lint_off UNUSEDSIGNAL */
            wire unused_lrf = trk_nx_in ^ cpt_nx_in ^ (^tk_q) ^ (^cp_q);
            /* verilator lint_on UNUSEDSIGNAL */
        end
    endgenerate
    always @(posedge clk) if (ec) begin
        rnew_d <= rnew_in; rold_d <= rold_in; cap_d <= cap_in;
    end

    // ---- stage 0: the shared registers (the right pixels' shift register, the texture sums). The left
    // pixels, the drop flag and the column address reach every lane: each group of LG lanes has its own
    // copy, loaded from its range's copy of stage D (`keep`), so no register drives all lanes across the die.
    reg [PW-1:0] rnew, rold, lnew, lold;
    reg [5:0]    cap;
    reg          init, sub;
    reg [XW-1:0] xa00, xa0, xa;        // xa0: the address of this stage's inputs (stage D's one clock later)
    always @(posedge clk) if (ec) begin
        xa00 <= xe_q[NQ*XW +: XW];
        xa0 <= xa00;
        rnew <= rnew_d; rold <= rold_d; cap <= cap_d; init <= in_q[NQ]; xa <= xa0;
        lnew <= ln_q[NQ*PW +: PW]; lold <= lo_q[NQ*PW +: PW]; sub <= sb_q[NQ];    // the texture sums' copy
    end

    // ---- stage 1: absolute differences of the new and the old row, every disparity
    // the right view's shift register: index k holds rnew / rold of k steps before (BR = 0: columns
    // x-1 .. x-(NDISP-1)); with borders it reaches the taps the lanes' registers load from (d + BR - 2)
    localparam integer NT = (NDISP + BR - 3 > NDISP - 1) ? NDISP + BR - 3 : NDISP - 1;
    reg [PW-1:0] rn_sr [1:NT];          // new and old row
    reg [PW-1:0] ro_sr [1:NT];
    integer k;
    always @(posedge clk) if (en[sbm_en_cost_front(0)]) begin
        rn_sr[1] <= rnew; ro_sr[1] <= rold;
    end
    always @(posedge clk)
        for (k = 2; k <= NT; k = k + 1)
            if (en[sbm_en_cost_front((k < NDISP ? k : NDISP - 1) / LG)]) begin
                rn_sr[k] <= rn_sr[k-1]; ro_sr[k] <= ro_sr[k-1];
            end
    // tap j of the register as the lanes load it: rnew_d (j = -1, stage D), rnew (0), rn_sr[j]
    function [PW-1:0] tap_n(input integer j);
        tap_n = (j < 0) ? rnew_d : (j == 0) ? rnew : rn_sr[(j < 1) ? 1 : j];
    endfunction
    function [PW-1:0] tap_o(input integer j);
        tap_o = (j < 0) ? rold_d : (j == 0) ? rold : ro_sr[(j < 1) ? 1 : j];
    endfunction

    reg [5:0]          tdn1, tdo1;
    reg                init1;
    reg [XW-1:0]       xa1;
    wire [PW-1:0] capw = {{(PW-6){1'b0}}, cap};
    /* verilator lint_off UNUSEDSIGNAL */
    wire [PW-1:0] tn = absdiff(lnew, capw);   // <= cap <= 63 for xsobel (texture unused for none)
    wire [PW-1:0] to = absdiff(lold, capw);
    /* verilator lint_on UNUSEDSIGNAL */
    always @(posedge clk) if (ec) begin
        tdn1 <= tn[5:0]; tdo1 <= sub ? to[5:0] : 6'd0;
        init1 <= init; xa1 <= xa;
    end

    // ---- stage 2: the change of each column sum; the column's sums read from the RAM
    reg [6:0]              tdl2;
    reg [XW-1:0]           xa2;
    reg                    first3;      // window sum: restart (address 1 = column 0)
    reg                    hsub2;       // the drop flag one stage early, for the copies
    reg                    col1_2;      // xa2 == 1 (each lane group has its own copy for its mask)
    always @(posedge clk) if (ec) begin
        tdl2 <= {1'b0, tdn1} - {1'b0, tdo1};
        xa2 <= xa1;
        col1_2 <= (xa1 == X_ONE);
        hsub2 <= (xa1 == {XW{1'b0}}) || (xa1 > X_BLOCK);
    end

    // The restart and drop flags of stages 3-5 reach every lane: each lane (and the texture sum, lane
    // NDISP) has its own copy of them, loaded from its group's flags (g_init1, g_hsub2, g_first3, below; the
    // texture sum from the shared ones), so a flag's flip-flop drives one lane's bits and the broadcast is a
    // route between flip-flops within a group.
    wire [NDISP:0] init2v, hsub3v, first4v;
    wire [NG-1:0]  g_init1, g_hsub2, g_first3;
    genvar d, g;
    generate
        for (d = 0; d <= NDISP; d = d + 1) begin : g_flags
            localparam integer GI = (d < NDISP) ? d / LG : 0;
            wire e = en[(d < NDISP) ? sbm_en_cost_front(GI) : sbm_en_cost_shared(NDISP)];
            wire e2 = en[(d < NDISP) ? sbm_en_cost_back(NDISP, GI) : sbm_en_cost_shared(NDISP)];     // stages 4-5
            wire fi = (d < NDISP) ? g_init1[GI] : init1;
            wire fh = (d < NDISP) ? g_hsub2[GI] : hsub2;
            wire ff = (d < NDISP) ? g_first3[GI] : first3;
            reg i_c, h_c, f_c;
            (* keep *) always @(posedge clk) if (e) i_c <= fi;
            (* keep *) always @(posedge clk) if (e2) h_c <= fh;
            (* keep *) always @(posedge clk) if (e2) f_c <= ff;
            assign init2v[d] = i_c;
            assign hsub3v[d] = h_c;
            assign first4v[d] = f_c;
        end
    endgenerate

    // ---- the lanes, LG to a group: stage 1's differences, stage 2's change, stage 3's new column sums
    // (written back at the next enabled clock into the group's own RAM), their mask
    wire [NDISP*CW-1:0] csm3;           // masked new column sums
    /* verilator lint_off UNUSEDSIGNAL */   // (BR > 0: every lane has its right pixel)
    wire [NDISP-1:0]    has_right3;     // lanes with a right pixel at this column (d <= column)
    /* verilator lint_on UNUSEDSIGNAL */
    generate
        for (g = 0; g < NG; g = g + 1) begin : g_grp
            localparam integer D0 = g * LG;
            localparam integer NL = (NDISP - D0 < LG) ? NDISP - D0 : LG;
            localparam integer Q = g * NQ / NG;     // the range of groups whose stage-D copy feeds this one
            wire eg = en[sbm_en_cost_front(g)];
            reg [PW-1:0] ln_c, lo_c;
            reg          sb_c, c1_c;
            // the group's own address line, stage D's copy delayed: rb_c (as xa00), read addresses (as
            // xa0, xa), then as xa1, xa2, xa3 (the write address), so that no shared address register
            // reaches every group's RAM; and its own flags from it
            // and its copy of init: i0_c, i1_c (as init, init1), hs_c (as hsub2), f3_c (as first3)
            reg [XW-1:0] rb_c, ra_c, ra2_c, a1_c, a2_c, wa_c;
            reg          i0_c, i1_c, hs_c, f3_c;
            /* verilator lint_off UNUSEDSIGNAL */
            wire         tk_g, cp_g;    // (BR > 0) the group's copies of trk and cpt
            /* verilator lint_on UNUSEDSIGNAL */
            if (BR > 0) begin : g_lrf_g
                reg tk_r, cp_r;
                (* keep *) always @(posedge clk) if (eg) tk_r <= tk_q[Q];
                (* keep *) always @(posedge clk) if (eg) cp_r <= cp_q[Q];
                assign tk_g = tk_r;
                assign cp_g = cp_r;
            end else begin : g_no_lrf_g
                assign tk_g = 1'b0;
                assign cp_g = 1'b0;
            end
            (* keep *) always @(posedge clk) if (eg) ln_c <= ln_q[Q*PW +: PW];
            (* keep *) always @(posedge clk) if (eg) lo_c <= lo_q[Q*PW +: PW];
            (* keep *) always @(posedge clk) if (eg) sb_c <= sb_q[Q];
            (* keep *) always @(posedge clk) if (eg) rb_c <= xe_q[Q*XW +: XW];
            (* keep *) always @(posedge clk) if (eg) ra_c <= rb_c;
            (* keep *) always @(posedge clk) if (eg) ra2_c <= ra_c;
            (* keep *) always @(posedge clk) if (eg) a1_c <= ra2_c;
            (* keep *) always @(posedge clk) if (eg) a2_c <= a1_c;
            (* keep *) always @(posedge clk) if (eg) wa_c <= a2_c;
            (* keep *) always @(posedge clk) if (eg) c1_c <= (a1_c == X_ONE);
            (* keep *) always @(posedge clk) if (eg) i0_c <= in_q[Q];
            (* keep *) always @(posedge clk) if (eg) i1_c <= i0_c;
            (* keep *) always @(posedge clk) if (eg) hs_c <= (a1_c == {XW{1'b0}}) || (a1_c > X_BLOCK);
            (* keep *) always @(posedge clk) if (eg) f3_c <= c1_c;
            assign g_init1[g] = i1_c;
            assign g_hsub2[g] = hs_c;
            assign g_first3[g] = f3_c;

            reg [NL*PW-1:0]     adn1, ado1;
            reg [NL*(PW+1)-1:0] dl2;      // adn - ado, two's complement
            reg [NL*CW-1:0]     cs3;
            wire [NL*CW-1:0]    rd2;
            integer m;
            for (d = 0; d < NL; d = d + 1) begin : g_ad
                localparam integer DD = D0 + d;
                wire [PW-1:0] rn, ro;
                if (BR == 0) begin : g_move
                    assign rn = (DD == 0) ? rnew : rn_sr[(DD == 0) ? 1 : DD];
                    assign ro = (DD == 0) ? rold : ro_sr[(DD == 0) ? 1 : DD];
                end else begin : g_lane_reg
                    // the lane's right pixels (above): loaded with stage 0, for the column it then holds
                    reg [PW-1:0] rl_n, rl_o;
                    initial begin rl_n = {PW{1'b0}}; rl_o = {PW{1'b0}}; end
                    always @(posedge clk) if (eg) begin
                        if (tk_g) begin
                            rl_n <= tap_n(DD + BR - 2); rl_o <= tap_o(DD + BR - 2);
                        end else if (cp_g) begin
                            rl_n <= tap_n(DD - 1); rl_o <= tap_o(DD - 1);
                        end
                    end
                    assign rn = rl_n;
                    assign ro = rl_o;
                end
                always @(posedge clk) if (eg) begin
                    adn1[d*PW +: PW] <= absdiff(ln_c, rn);
                    ado1[d*PW +: PW] <= sb_c ? absdiff(lo_c, ro) : {PW{1'b0}};
                end
            end
            always @(posedge clk) if (eg) begin
                for (m = 0; m < NL; m = m + 1)
                    dl2[m*(PW+1) +: PW+1] <= {1'b0, adn1[m*PW +: PW]} - {1'b0, ado1[m*PW +: PW]};
                for (m = 0; m < NL; m = m + 1)
                    cs3[m*CW +: CW] <= (init2v[D0 + m] ? {CW{1'b0}} : rd2[m*CW +: CW]) +
                                       {{(CW-PW-1){dl2[m*(PW+1) + PW]}}, dl2[m*(PW+1) +: PW+1]};
            end
            sbm_sdp_ram #(.WIDTH(NL * CW), .DEPTH(MAX_WIDTH), .AW(XW), .OUTREG(OUTREG)) u_cols (
                .clk(clk),
                .we(eg), .waddr(wa_c), .wdata(cs3),
                .re(eg), .raddr((OUTREG == 2) ? ra_c : ra2_c), .rdata(rd2)
            );
            // disparities with a right pixel at this column: bit d set for columns >= d (shifts in ones)
            for (d = 0; d < NL; d = d + 1) begin : g_mask
                localparam integer DD = D0 + d;
                reg hr;
                if (DD == 0 || BR > 0) begin : g_first
                    always @(posedge clk) if (eg) hr <= 1'b1;
                end else begin : g_next
                    always @(posedge clk) if (eg) hr <= c1_c ? 1'b0 : has_right3[DD - 1];
                end
                assign has_right3[DD] = hr;
                assign csm3[DD*CW +: CW] = hr ? cs3[d*CW +: CW] : {CW{1'b0}};
            end
        end
    endgenerate

    // the texture column sums: their own RAM on the shared enable
    reg [TCW-1:0]  tcs3;
    wire [TCW-1:0] trd2;
    reg [XW-1:0]   xa3;
    always @(posedge clk) if (ec) begin
        tcs3 <= (init2v[NDISP] ? {TCW{1'b0}} : trd2) + {{(TCW-7){tdl2[6]}}, tdl2};
        xa3 <= xa2;
        first3 <= col1_2;
    end
    sbm_sdp_ram #(.WIDTH(TCW), .DEPTH(MAX_WIDTH), .AW(XW), .OUTREG(OUTREG)) u_tcols (
        .clk(clk),
        .we(ec), .waddr(xa3), .wdata(tcs3),
        .re(ec), .raddr((OUTREG == 2) ? xa0 : xa), .rdata(trd2)
    );

    // ---- stage 4: the window sums' change, with the column sum BLOCK steps back from a ring
    // One ring (LUT RAM, read asynchronously) per lane, each with its own copy of the ring pointer, so
    // that no pointer register drives the address inputs of every lane's RAM across the die.
    wire [NDISP*CW+TCW-1:0] ring_in = {tcs3, csm3};
    wire [NDISP*CW+TCW-1:0] oldest;
    generate
        for (d = 0; d <= NDISP; d = d + 1) begin : g_ring
            localparam integer RW = (d < NDISP) ? CW : TCW;
            localparam integer RB = d * CW;
            wire e = en[(d < NDISP) ? sbm_en_cost_back(NDISP, d / LG) : sbm_en_cost_shared(NDISP)];
            reg [RW-1:0] ring [0:BLOCK-1];
            // the pointer needs no reset (a word is read BLOCK steps after it was written, at whatever
            // position), only a defined start: so the reset does not reach every lane
            reg [RA-1:0] rp;
            initial rp = {RA{1'b0}};
            (* keep *) always @(posedge clk)
                if (e) rp <= (rp == RING_LAST) ? {RA{1'b0}} : rp + 1'b1;
            always @(posedge clk) if (e) ring[rp] <= ring_in[RB +: RW];
            assign oldest[RB +: RW] = ring[rp];
        end
    endgenerate

    // ---- stages 4 and 5: the window sums' change, then the running window sums
    reg [NDISP*SW-1:0] e4, s5;
    reg [TW-1:0]       te4, ts5;
    integer n;
    always @(posedge clk)
        for (n = 0; n < NDISP; n = n + 1)
            if (en[sbm_en_cost_back(NDISP, n / LG)]) begin
                e4[n*SW +: SW] <= {{(SW-CW){1'b0}}, csm3[n*CW +: CW]} -
                                  (hsub3v[n] ? {{(SW-CW){1'b0}}, oldest[n*CW +: CW]} : {SW{1'b0}});
                s5[n*SW +: SW] <= (first4v[n] ? {SW{1'b0}} : s5[n*SW +: SW]) + e4[n*SW +: SW];
            end
    always @(posedge clk) if (ec) begin
        te4 <= {{(TW-TCW){1'b0}}, tcs3} -
               (hsub3v[NDISP] ? {{(TW-TCW){1'b0}}, oldest[NDISP*CW +: TCW]} : {TW{1'b0}});
        ts5 <= (first4v[NDISP] ? {TW{1'b0}} : ts5) + te4;
    end
    assign sad = s5;
    assign tex = ts5;
endmodule
`default_nettype wire
