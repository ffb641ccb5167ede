// sbm_cost_inc: the SAD cost of every disparity and the texture sum, computed incrementally: the same
// outputs as sbm_cost for the windows of valid centres, with two absolute differences per disparity and
// clock instead of BLOCK, and the column sums kept in block RAM.
//   column sum  C_d(x) of the rows newest-BLOCK+1 .. newest, one per column address in a RAM word of
//               NDISP x CW bits (plus the texture column sum), updated once per row:
//               C_d(x) += |Lnew(x) - Rnew(x-d)| - |Lold(x) - Rold(x-d)|   (init: C_d = the new term;
//               sub = 0: nothing dropped), in modular CW-bit arithmetic, exact once BLOCK rows are in
//   window sum  S_d = sum of the last BLOCK column sums, a running sum restarted at column 0 (address 1):
//               S_d += C_d(x) - C_d(x - BLOCK), the last BLOCK column sums in a small LUT-RAM ring
//   sad[d] = S_d, tex = the same sums over |Lp - cap| of the left view.
// Column sums of columns x < d (no right pixel) enter the window sum as 0, so nothing undefined ever does.
// The step at address xa carries column xa - 1 (column W - 1 at xa = 0, after the row's last address).
// Latency: 6 enabled clocks from (lnew, rnew, lold, rold) to sad/tex. Throughput: one column per enabled
// clock; a column address is read (output registered) 3 enabled clocks before it is written back (4 for
// BLOCK >= 5, through two output registers), so rows need >= 4 columns (>= 5; the core requires BLOCK + 1).
`default_nettype none
module sbm_cost_inc #(
    parameter integer MAX_WIDTH = 640,
    parameter integer XW        = 10,
    parameter integer NDISP     = 64,
    parameter integer BLOCK     = 9,
    parameter integer PW        = 7,
    parameter integer CW        = 11,   // column-sum width
    parameter integer SW        = 14,   // window-sum width
    parameter integer TW        = 13    // texture-sum width
) (
    input  wire                clk,
    input  wire                en,
    input  wire [XW-1:0]       xa_in,   // the step's column address
    input  wire                init_in, // the column sums start with this row
    input  wire                sub_in,  // drop the old row (lold, rold) from the column sums
    input  wire [PW-1:0]       lnew_in,
    input  wire [PW-1:0]       rnew_in,
    input  wire [PW-1:0]       lold_in,
    input  wire [PW-1:0]       rold_in,
    input  wire [5:0]          cap_in,
    output wire [NDISP*SW-1:0] sad,
    output wire [TW-1:0]       tex
);
    localparam integer TCW = $clog2(BLOCK * 63 + 1);   // texture column-sum width
    localparam integer MW  = NDISP * CW + TCW;         // column-sum RAM word
    localparam integer HW  = NDISP * CW + TCW;         // ring word (masked column sums)
    localparam integer RA  = (BLOCK <= 2) ? 1 : $clog2(BLOCK);
    localparam integer BLOCK_M1 = BLOCK - 1;
    localparam [RA-1:0] RING_LAST = BLOCK_M1[RA-1:0];
    localparam [XW-1:0] X_BLOCK = BLOCK[XW-1:0];

    function [PW-1:0] absdiff(input [PW-1:0] a, input [PW-1:0] b);
        absdiff = (a > b) ? a - b : b - a;
    endfunction

    // ---- stage 0: the inputs registered. The left pixels and the drop flag reach every lane: each group
    // of LG lanes has its own copy (`keep` stops the synthesis merging them), so no register drives all
    // lanes' absolute differences across the die, and a block-RAM output (lold, rold) drives one register.
    localparam integer LG = 8;
    localparam integer NG = (NDISP + LG - 1) / LG;
    reg [PW-1:0] rnew, rold;
    reg [5:0]    cap;
    reg          init;
    reg [XW-1:0] xa;
    always @(posedge clk) if (en) begin
        rnew <= rnew_in; rold <= rold_in; cap <= cap_in; init <= init_in; xa <= xa_in;
    end
    wire [NG*PW-1:0] lnew_g, lold_g;
    wire [NG-1:0]    sub_g;
    genvar g;
    generate
        for (g = 0; g < NG; g = g + 1) begin : g_lcopy
            reg [PW-1:0] ln_c, lo_c;
            reg          sb_c;
            (* keep *) always @(posedge clk) if (en) ln_c <= lnew_in;
            (* keep *) always @(posedge clk) if (en) lo_c <= lold_in;
            (* keep *) always @(posedge clk) if (en) sb_c <= sub_in;
            assign lnew_g[g*PW +: PW] = ln_c;
            assign lold_g[g*PW +: PW] = lo_c;
            assign sub_g[g] = sb_c;
        end
    endgenerate
    wire [PW-1:0] lnew = lnew_g[PW-1:0], lold = lold_g[PW-1:0];   // group 0's copy: the texture sums
    wire          sub  = sub_g[0];

    // ---- stage 1: absolute differences of the new and the old row, every disparity
    reg [PW-1:0] rn_sr [1:NDISP-1];     // right view, columns x-1 .. x-(NDISP-1), new and old row
    reg [PW-1:0] ro_sr [1:NDISP-1];
    integer k;
    always @(posedge clk) if (en) begin
        rn_sr[1] <= rnew; ro_sr[1] <= rold;
        for (k = 2; k < NDISP; k = k + 1) begin
            rn_sr[k] <= rn_sr[k-1]; ro_sr[k] <= ro_sr[k-1];
        end
    end

    reg [NDISP*PW-1:0] adn1, ado1;
    reg [5:0]          tdn1, tdo1;
    reg                init1;
    reg [XW-1:0]       xa1;
    wire [PW-1:0] capw = {{(PW-6){1'b0}}, cap};
    /* verilator lint_off UNUSEDSIGNAL */
    wire [PW-1:0] tn = absdiff(lnew, capw);   // <= cap <= 63 for xsobel (texture unused for none)
    wire [PW-1:0] to = absdiff(lold, capw);
    /* verilator lint_on UNUSEDSIGNAL */
    genvar d;
    generate
        for (d = 0; d < NDISP; d = d + 1) begin : g_ad
            wire [PW-1:0] rn = (d == 0) ? rnew : rn_sr[(d == 0) ? 1 : d];
            wire [PW-1:0] ro = (d == 0) ? rold : ro_sr[(d == 0) ? 1 : d];
            always @(posedge clk) if (en) begin
                adn1[d*PW +: PW] <= absdiff(lnew_g[(d / LG)*PW +: PW], rn);
                ado1[d*PW +: PW] <= sub_g[d / LG] ? absdiff(lold_g[(d / LG)*PW +: PW], ro) : {PW{1'b0}};
            end
        end
    endgenerate
    always @(posedge clk) if (en) begin
        tdn1 <= tn[5:0]; tdo1 <= sub ? to[5:0] : 6'd0;
        init1 <= init; xa1 <= xa;
    end

    // ---- stage 2: the change of each column sum; the column's sums read from the RAM
    reg [NDISP*(PW+1)-1:0] dl2;         // adn - ado, two's complement
    reg [6:0]              tdl2;
    reg [XW-1:0]           xa2;
    reg                    col1_2;      // xa2 == 1 (registered: it restarts the lanes' masks and sums)
    wire [MW-1:0]          rd2;
    integer m;
    always @(posedge clk) if (en) begin
        for (m = 0; m < NDISP; m = m + 1)
            dl2[m*(PW+1) +: PW+1] <= {1'b0, adn1[m*PW +: PW]} - {1'b0, ado1[m*PW +: PW]};
        tdl2 <= {1'b0, tdn1} - {1'b0, tdo1};
        xa2 <= xa1;
        col1_2 <= (xa1 == {{(XW-1){1'b0}}, 1'b1});
    end

    // The restart and drop flags of stages 3-5 reach every lane: each lane (and the texture sum, lane
    // NDISP) has its own copy of them, so a flag's flip-flop drives one lane's bits and the broadcast is a
    // route between flip-flops. `keep` on each copy's block stops the synthesis merging the copies.
    wire [NDISP:0] init2v, hsub3v, first4v;
    reg            hsub2;               // the drop flag one stage early, for the copies
    reg            first3;              // window sum: restart (address 1 = column 0)
    always @(posedge clk) if (en) hsub2 <= (xa1 == {XW{1'b0}}) || (xa1 > X_BLOCK);
    generate
        for (d = 0; d <= NDISP; d = d + 1) begin : g_flags
            reg i_c, h_c, f_c;
            (* keep *) always @(posedge clk) if (en) i_c <= init1;
            (* keep *) always @(posedge clk) if (en) h_c <= hsub2;
            (* keep *) always @(posedge clk) if (en) f_c <= first3;
            assign init2v[d] = i_c;
            assign hsub3v[d] = h_c;
            assign first4v[d] = f_c;
        end
    endgenerate

    // ---- stage 3: the new column sums, written back at the next enabled clock
    reg [MW-1:0]   cs3;
    reg [XW-1:0]   xa3;
    always @(posedge clk) if (en) begin
        for (m = 0; m < NDISP; m = m + 1)
            cs3[m*CW +: CW] <= (init2v[m] ? {CW{1'b0}} : rd2[m*CW +: CW]) +
                               {{(CW-PW-1){dl2[m*(PW+1) + PW]}}, dl2[m*(PW+1) +: PW+1]};
        cs3[NDISP*CW +: TCW] <= (init2v[NDISP] ? {TCW{1'b0}} : rd2[NDISP*CW +: TCW]) + {{(TCW-7){tdl2[6]}}, tdl2};
        xa3 <= xa2;
        first3 <= col1_2;
    end

    // The column sums' RAM. For BLOCK >= 5 (rows of at least 6 columns) it is read one step earlier,
    // from the input address, through two output registers (the block RAM's 4.3 ns clock-to-output then
    // ends at a register beside it); a column is then read 4 enabled clocks before it is written back.
    // BLOCK 3 allows rows of 4 columns, so it keeps one output register and reads 3 clocks before.
    generate
        if (BLOCK >= 5) begin : g_cols2
            sbm_sdp_ram #(.WIDTH(MW), .DEPTH(MAX_WIDTH), .AW(XW), .OUTREG(2)) u_cols (
                .clk(clk),
                .we(en), .waddr(xa3), .wdata(cs3),
                .re(en), .raddr(xa_in), .rdata(rd2)
            );
        end else begin : g_cols1
            sbm_sdp_ram #(.WIDTH(MW), .DEPTH(MAX_WIDTH), .AW(XW), .OUTREG(1)) u_cols (
                .clk(clk),
                .we(en), .waddr(xa3), .wdata(cs3),
                .re(en), .raddr(xa), .rdata(rd2)
            );
        end
    endgenerate

    // Disparities with a right pixel at this column: bit d set for columns >= d (shifts in ones).
    reg [NDISP-1:0] has_right3;
    always @(posedge clk) if (en) begin
        if (col1_2) has_right3 <= {{(NDISP-1){1'b0}}, 1'b1};
        else has_right3 <= {has_right3[NDISP-2:0], 1'b1};
    end
    wire [HW-1:0] csm3;
    generate
        for (d = 0; d < NDISP; d = d + 1) begin : g_mask
            assign csm3[d*CW +: CW] = has_right3[d] ? cs3[d*CW +: CW] : {CW{1'b0}};
        end
    endgenerate
    assign csm3[NDISP*CW +: TCW] = cs3[NDISP*CW +: TCW];

    // ---- stage 4: the window sums' change, with the column sum BLOCK steps back from a ring
    // One ring (LUT RAM, read asynchronously) per lane, each with its own copy of the ring pointer, so
    // that no pointer register drives the address inputs of every lane's RAM across the die.
    wire [HW-1:0] oldest;
    generate
        for (d = 0; d <= NDISP; d = d + 1) begin : g_ring
            localparam integer RW = (d < NDISP) ? CW : TCW;
            localparam integer RB = d * CW;
            reg [RW-1:0] ring [0:BLOCK-1];
            // the pointer needs no reset (a word is read BLOCK steps after it was written, at whatever
            // position), only a defined start: so the reset does not reach every lane
            reg [RA-1:0] rp;
            initial rp = {RA{1'b0}};
            (* keep *) always @(posedge clk)
                if (en) rp <= (rp == RING_LAST) ? {RA{1'b0}} : rp + 1'b1;
            always @(posedge clk) if (en) ring[rp] <= csm3[RB +: RW];
            assign oldest[RB +: RW] = ring[rp];
        end
    endgenerate

    reg [NDISP*SW-1:0] e4;
    reg [TW-1:0]       te4;
    always @(posedge clk) if (en) begin
        for (m = 0; m < NDISP; m = m + 1)
            e4[m*SW +: SW] <= {{(SW-CW){1'b0}}, csm3[m*CW +: CW]} -
                              (hsub3v[m] ? {{(SW-CW){1'b0}}, oldest[m*CW +: CW]} : {SW{1'b0}});
        te4 <= {{(TW-TCW){1'b0}}, csm3[NDISP*CW +: TCW]} -
               (hsub3v[NDISP] ? {{(TW-TCW){1'b0}}, oldest[NDISP*CW +: TCW]} : {TW{1'b0}});
    end

    // ---- stage 5: the running window sums
    reg [NDISP*SW-1:0] s5;
    reg [TW-1:0]       ts5;
    always @(posedge clk) if (en) begin
        for (m = 0; m < NDISP; m = m + 1)
            s5[m*SW +: SW] <= (first4v[m] ? {SW{1'b0}} : s5[m*SW +: SW]) + e4[m*SW +: SW];
        ts5 <= (first4v[NDISP] ? {TW{1'b0}} : ts5) + te4;
    end
    assign sad = s5;
    assign tex = ts5;
endmodule
`default_nettype wire
