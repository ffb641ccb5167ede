// sbm_lr_check: OpenCV StereoBM's left-right check (validateDisparity, disp12MaxDiff >= 0) on a stream of
// decided centres, one per enabled clock, row after row, with no second matcher: the winning costs are
// reused ("claims").
//   pass 1  every taking part centre x (in_ok: inside the check's columns, with a valid disparity d in
//           1/16 px) claims slot x - ((d + 8) >> 4); a slot keeps the claim of the lowest cost, compared
//           as OpenCV's int16, the first x on equal costs
//   pass 2  x becomes invalid when both slots x - (d >> 4) and x - ((d + 15) >> 4) hold a claim that
//           differs from d by more than 16 * lim (and the check is on)
// The disparities are relative to the frame's minDisparity (0 .. 16 (NDISP - 1), invalid -16), so the
// slots are too: minDisparity never enters this block.
// Slots: the claim region holds the NDISP slots a centre can still claim (index k = slot x - k after the
// centre x's step: the claim of rounded disparity k lands at index k), with their claim, cost and
// disparity; a slot then moves into the final region (NDISP slots, claim and disparity). A centre is checked
// NDISP steps after its claim, when every slot it reads is final: final index j holds the slot j to the left
// of the centre checked, so it reads indices d >> 4 and (d + 15) >> 4 through two multiplexer levels
// (groups of 8).
// Rows need no flag: a row's slots and the next row's are apart in the stream as long as each row has its
// width in steps and its centres taking part lie in OpenCV's columns [max(maxD + 1, 0), W + min(minD, 0))
// (frames that differ in minDisparity or width need a row of steps without claims between them: the core's
// flush row).
// Latency: sbm_pipeline.vh's sbm_lat_lr(NDISP) = NDISP + SBM_LAT_LR_EXTRA enabled clocks, in sbm_delay's
// sense (disp shows the centre presented that many enabled clocks before). Throughput: one centre per
// enabled clock.
// Cost: NDISP x (IW + 21) flip-flops of claims, NDISP x (IW + 5) of final slots, the centres' delay line
// (NDISP x (IW + 26) bits, the last 16 words in LUT RAM), NDISP cost compares, stage A's cost and
// disparity in one copy per 8 indices; alone at NDISP 64 (make synth CONFIG=lr-check) 4,464 LUT, 4,571 FF.
`default_nettype none
module sbm_lr_check #(
    parameter integer NDISP = 64,   // disparities a frame searches (minD .. minD + NDISP - 1), >= 2
    parameter integer IW    = 6     // index width: $clog2(NDISP) (1 for NDISP = 2)
) (
    input  wire        clk,
    input  wire        en,
    input  wire        in_ok,     // the centre takes part: inside the check's columns, valid disparity
    input  wire [15:0] in_disp,   // its disparity, 1/16 px relative to minD: 0 .. 16 (NDISP - 1) when in_ok
    input  wire [15:0] in_cost,   // its winning SAD as OpenCV's int16 (the low 16 bits, signed)
    input  wire        in_on,     // the check is on for this centre's frame (disp12MaxDiff >= 0)
    input  wire [7:0]  in_lim,    // disp12MaxDiff, 0 .. 255, with the centre
    output reg  [15:0] disp       // in_disp, or -16 where the check invalidates the centre
);
`include "sbm_pipeline.vh"
    generate
        `SBM_REQUIRE(g_bad_ndisp, NDISP >= 2, "sbm_lr_check: NDISP must be at least 2")
        `SBM_REQUIRE(g_bad_iw, IW == ((NDISP <= 2) ? 1 : $clog2(NDISP)), "sbm_lr_check: IW must be $clog2(NDISP)")
    endgenerate
    localparam integer DW  = IW + 4;                 // a relative disparity in 1/16 px
    localparam integer NGR = (NDISP + 7) / 8;        // final slots in groups of 8 for the first level
    localparam integer GW  = (NGR <= 1) ? 1 : $clog2(NGR);
    localparam integer EW  = ((DW > 12) ? DW : 12) + 2;   // signed width of d +- 16 lim
    localparam [15:0]  INV = 16'hFFF0;               // -16

    // ---- stage A: the centre registered, its claim's index (the rounded disparity, one-hot) and read offsets.
    // The rounded index (d + 8) >> 4 is the integer part plus the fraction's top bit, so the one-hot index
    // is the integer part's decode, moved up one where that bit is set: no adder in front of the decode
    // (on ffe8238 the adder's carry chain behind a 42-tile route from the decision was A-all's worst path).
    // For d in range the move never leaves the NDISP indices: d >> 4 = NDISP - 1 only with fraction 0.
    wire [IW-1:0]    d_int = in_disp[IW+3:4];
    wire [NDISP-1:0] d_hot = {{(NDISP-1){1'b0}}, 1'b1} << d_int;
    /* verilator lint_off UNUSEDSIGNAL */        // (bits 3:0 are the fraction; the top bit is 0 for d in range)
    wire [DW:0]   d_up  = {1'b0, in_disp[DW-1:0]} + 15;
    /* verilator lint_on UNUSEDSIGNAL */
    reg           ok_a;
    reg [NDISP-1:0] sel_a;                        // one-hot: the index its claim lands at (none if !in_ok)
    reg [IW-1:0]  j1_a;                           // (d + 15) >> 4 (d >> 4 is a part of disp_a)
    reg [15:0]    disp_a;
    reg           on_a;
    reg [7:0]     lim_a;
    always @(posedge clk) if (en) begin
        ok_a <= in_ok;
        sel_a <= !in_ok ? {NDISP{1'b0}} : in_disp[3] ? {d_hot[NDISP-2:0], 1'b0} : d_hot;
        j1_a <= d_up[IW+3:4];
        disp_a <= in_disp; on_a <= in_on; lim_a <= in_lim;
    end

    // ---- pass 1: the claim region. Each step moves every slot one index on (a fresh, unclaimed slot at
    // index 0) and lets stage A's centre claim its index (sel_a) if the slot arriving there is unclaimed or costs
    // more (strictly: on equal costs the earlier centre keeps it).
    reg [NDISP-1:0]    cv;                          // claimed
    /* verilator lint_off UNUSEDSIGNAL */        // (the last slot's cost: a final slot keeps none)
    reg [NDISP*16-1:0] cc;                          // the claim's cost
    /* verilator lint_on UNUSEDSIGNAL */
    reg [NDISP*DW-1:0] cd;                          // the claim's disparity
    // stage A's cost and disparity in one copy per group of 8 indices (`keep`), so that no register drives
    // all NDISP compares and multiplexers
    localparam integer NCG = (NDISP + 7) / 8;
    wire [NCG*16-1:0] c_q;
    wire [NCG*DW-1:0] d_q;
    genvar k;
    generate
        for (k = 0; k < NCG; k = k + 1) begin : g_copy
            reg [15:0]   c_c;
            reg [DW-1:0] d_c;
            (* keep *) always @(posedge clk) if (en) begin c_c <= in_cost; d_c <= in_disp[DW-1:0]; end
            assign c_q[k*16 +: 16] = c_c;
            assign d_q[k*DW +: DW] = d_c;
        end
        for (k = 0; k < NDISP; k = k + 1) begin : g_claim
            wire [15:0]   c_k = c_q[(k/8)*16 +: 16];       // its group's copy of stage A's cost, disparity
            wire [DW-1:0] d_k = d_q[(k/8)*DW +: DW];
            wire          pv;
            wire [15:0]   pc;
            wire [DW-1:0] pd;
            if (k == 0) begin : g_fresh
                assign pv = 1'b0; assign pc = 16'd0; assign pd = {DW{1'b0}};
            end else begin : g_shift
                assign pv = cv[k-1]; assign pc = cc[(k-1)*16 +: 16]; assign pd = cd[(k-1)*DW +: DW];
            end
            wire take = sel_a[k] && (!pv || ($signed(c_k) < $signed(pc)));
            always @(posedge clk) if (en) begin
                cv[k] <= pv || take;
                cc[k*16 +: 16] <= take ? c_k : pc;
                cd[k*DW +: DW] <= take ? d_k : pd;
            end
        end
    endgenerate

    // ---- the final region: final index j holds the slot NDISP + j steps behind stage A's centre
    reg [NDISP-1:0]    fv;
    reg [NDISP*DW-1:0] fd;
    always @(posedge clk) if (en) begin
        fv <= {fv[NDISP-2:0], cv[NDISP-1]};
        fd <= {fd[(NDISP-1)*DW-1:0], cd[(NDISP-1)*DW +: DW]};
    end

    // ---- pass 2: the centre checked, NDISP steps after stage A (the delay line), registered (X)
    localparam integer PW = 1 + IW + 16 + 1 + 8;
    wire [PW-1:0] pay_q;
    sbm_lut_delay #(.WIDTH(PW), .LAT(NDISP)) u_dl (
        .clk(clk), .en(en), .d({ok_a, j1_a, disp_a, on_a, lim_a}), .q(pay_q));
    reg           ok_x, on_x;
    reg [IW-1:0]  j1_x;
    reg [15:0]    disp_x;
    reg [7:0]     lim_x;
    always @(posedge clk) if (en) {ok_x, j1_x, disp_x, on_x, lim_x} <= pay_q;
    wire [DW-1:0] d_x  = disp_x[DW-1:0];           // the relative disparity
    wire [IW-1:0] j0_x = disp_x[IW+3:4];            // d >> 4

    // M1: within each group of 8 final slots, the one at each read offset's low bits; the bounds d +- 16 lim
    localparam integer JW = (IW > 3) ? IW : 3;
    wire [JW-1:0] j0_xe = {{(JW-IW){1'b0}}, j0_x}, j1_xe = {{(JW-IW){1'b0}}, j1_x};   // at least the 3 low bits
    wire [NGR*8*(DW+1)-1:0] fpad;                   // {claimed, disparity} of every final index, 0 past NDISP
    reg  [NGR*(DW+1)-1:0]   m0, m1;
    genvar j;
    generate
        for (j = 0; j < NGR * 8; j = j + 1) begin : g_fpad
            if (j < NDISP) begin : g_slot
                assign fpad[j*(DW+1) +: DW+1] = {fv[j], fd[j*DW +: DW]};
            end else begin : g_none
                assign fpad[j*(DW+1) +: DW+1] = {(DW+1){1'b0}};
            end
        end
        for (j = 0; j < NGR; j = j + 1) begin : g_m1
            wire [8*(DW+1)-1:0] grp = fpad[j*8*(DW+1) +: 8*(DW+1)];
            always @(posedge clk) if (en) begin
                m0[j*(DW+1) +: DW+1] <= grp[j0_xe[2:0]*(DW+1) +: DW+1];
                m1[j*(DW+1) +: DW+1] <= grp[j1_xe[2:0]*(DW+1) +: DW+1];
            end
        end
    endgenerate
    reg                  ok_m, on_m;
    /* verilator lint_off UNUSEDSIGNAL */        // (the low 3 bits chose within the groups, at M1)
    reg [JW-1:0]         j0_m, j1_m;
    /* verilator lint_on UNUSEDSIGNAL */
    reg [15:0]           disp_m;
    reg signed [EW-1:0]  hi_m, lo_m;                // d + 16 lim, d - 16 lim
    wire signed [EW-1:0] d_xe   = $signed({{(EW-DW){1'b0}}, d_x});
    wire signed [EW-1:0] lim_xe = $signed({{(EW-12){1'b0}}, lim_x, 4'd0});
    always @(posedge clk) if (en) begin
        ok_m <= ok_x; on_m <= on_x; j0_m <= j0_xe; j1_m <= j1_xe; disp_m <= disp_x;
        hi_m <= d_xe + lim_xe; lo_m <= d_xe - lim_xe;
    end

    // M2: the group at each read offset's high bits
    wire [GW-1:0] g0, g1;
    generate
        if (NGR > 1) begin : g_groups
            assign g0 = j0_m[JW-1:3]; assign g1 = j1_m[JW-1:3];
        end else begin : g_one_group          // NDISP <= 8: the offsets have their 3 low bits only
            assign g0 = 1'b0; assign g1 = 1'b0;
        end
    endgenerate
    reg [DW:0]          h0, h1;
    reg                 ok_h, on_h;
    reg [15:0]          disp_h;
    reg signed [EW-1:0] hi_h, lo_h;
    always @(posedge clk) if (en) begin
        h0 <= m0[g0*(DW+1) +: DW+1]; h1 <= m1[g1*(DW+1) +: DW+1];
        ok_h <= ok_m; on_h <= on_m; disp_h <= disp_m; hi_h <= hi_m; lo_h <= lo_m;
    end

    // T: the test, registered: each slot claimed with a disparity outside [d - 16 lim, d + 16 lim] (two
    // compares of a carry chain each), so that the output's choice below is one LUT from registers (it
    // drives the set inputs of all 16 output bits)
    wire signed [EW-1:0] h0d = $signed({{(EW-DW){1'b0}}, h0[DW-1:0]});
    wire signed [EW-1:0] h1d = $signed({{(EW-DW){1'b0}}, h1[DW-1:0]});
    reg                  bad0_t, bad1_t, on_t;
    reg [15:0]           disp_t;
    always @(posedge clk) if (en) begin
        bad0_t <= h0[DW] && (h0d > hi_h || h0d < lo_h);
        bad1_t <= h1[DW] && (h1d > hi_h || h1d < lo_h);
        on_t   <= on_h && ok_h;
        disp_t <= disp_h;
    end
    // the output: invalid where both slots fail the test
    always @(posedge clk) if (en) disp <= (on_t && bad0_t && bad1_t) ? INV : disp_t;
endmodule
`default_nettype wire
