// sbm_prefilter_norm: OpenCV's NORMALIZED_RESPONSE prefilter of both views, one pixel per enabled clock
// (../shared/docs/stereobm-semantics.md, "Prefilter"; models/stereobm.py prefilter_normalized):
//   box  = the SIZE x SIZE sum of raw pixels around (y, x), coordinates clamped to the frame (replicated)
//   st   = 4 P(y, x) + P(y, x-1) + P(y, x+1) + P(y-1, x) + P(y+1, x), clamped likewise
//   val  = (st * SG - box * SS) >> 10 (a floor), SG0 = SIZE^2 / 8, SS = (1024 + SG0) / (2 SG0), SG = SG0 SS
//   out  = clamp(val, -cap, cap) + cap, in [0, 2 cap]
//
// The step at raster position (xi, yi) brings raw pixel (yi, xi); it completes the prefiltered pixel
// (yi - PR, xi - PR), PR = SIZE / 2, which wraps to the row before for xi < PR. The datapath behind reads
// that pixel as the step's own (sbm_input_ctrl counts the PR rows and columns into its lag).
// Borders, from two flags of each step: st_first (the step's row is row 0 of a frame) and st_last (its
// row is the frame's last). Rows above row 0 read row 0 and rows below the last read the last: the line
// buffer keeps, per column, the frame's row 0 and its last row beside the rows of the window, and each
// tap of the vertical sum takes one of them where its row lies outside the frame. Columns left of 0 and
// right of W - 1 read those columns' vertical sums, kept in two registers at each row's start; the
// column distances follow from xi alone (a row has at least SIZE columns, so a window spans at most one
// row's end). The rows of a frame's first PR steps complete the frame before's last rows (merged frames:
// the new frame's rows stand below the frame before's last row) or nothing (a frame from idle).
// Frames must have at least SIZE rows and columns (sbm_input_ctrl refuses smaller ones).
// Rows with steps past their width (TAILED = 1, the left-right check: every row runs at least PR padding
// steps past column W - 1, flagged by st_tail): the window's columns right of W - 1 are those steps', so
// they take column W - 1's sums, kept at the first of them (st_tail0), and the centres of the padding steps
// themselves are of no use (the cost holds column W - 1 there).
//
// Line buffer: one word per column of 2 PR rows plus the two edge rows, 16 bits each ({right, left}), read at
// xi through two output registers (OUTREG 2: the block RAM's clock-to-output ends at a flip-flop whose only
// load is the second, so that it can sit beside the RAM however far the taps' multiplexers are placed; the
// placer does not always put it there) and written
// back four steps later from a register (rows have at least SIZE >= 5 columns, so before the column's next
// read).
// Latency: sbm_pipeline.vh's sbm_lat_pf(2, SIZE) enabled clocks from a step to q (the vertical sums'
// and the box's adder trees, the constant products, the clamp's compares and its multiplexer are
// registered apart). Throughput: one pixel per enabled clock.
`default_nettype none
module sbm_prefilter_norm #(
    parameter integer MAX_WIDTH = 640,
    parameter integer XW        = 10,
    parameter integer SIZE      = 9,     // preFilterSize, odd 5 .. 21
    parameter integer TAILED    = 0      // 1: rows run at least SIZE / 2 padding steps past their width (above)
) (
    input  wire          clk,
    input  wire          en,
    input  wire [XW-1:0] st_xi,
    input  wire [15:0]   st_pix,      // {right, left} raw pixels of position (yi, xi)
    input  wire          st_first,    // the step's row is a frame's row 0
    input  wire          st_last,     // the step's row is a frame's last row
    input  wire          st_tail,     // (TAILED) the step is past its row's width
    input  wire          st_tail0,    // (TAILED) the step is the first past its row's width (column W)
    input  wire [5:0]    st_cap,      // the cap of the pixel this step completes
    output reg  [15:0]   q            // {right, left} prefiltered pixels (yi - PR, xi - PR), 0 .. 2 cap
);
`include "sbm_pipeline.vh"
    localparam integer PR   = SIZE / 2;
    localparam integer NT   = 2 * PR + 1;                 // taps of a sum: SIZE
    localparam integer NS   = 2 * PR + 2;                 // line-buffer slots: 2 PR rows, row 0, last row
    localparam integer WW   = NS * 16;
    localparam integer CS_W = $clog2(NT * 255 + 1);       // a vertical sum
    localparam integer BX_W = $clog2(NT * NT * 255 + 1);  // the box
    localparam integer LT   = $clog2(NT);                 // an adder tree's latency (sbm_adder_tree)
    localparam integer SG0  = SIZE * SIZE / 8;
    localparam integer SS   = (1024 + SG0) / (2 * SG0);
    localparam integer SG   = SG0 * SS;
    localparam integer PW_W = BX_W + 10;                  // the products' width (box * SS < 2^(BX_W+9))
    localparam integer RW   = 5;                          // row counters (saturate at 2 PR <= 20)
    localparam [RW-1:0] R_PR = PR[RW-1:0];
    localparam integer PR2 = 2 * PR;
    localparam [RW-1:0] R_2PR = PR2[RW-1:0];
    generate
        `SBM_REQUIRE(g_bad_size, SIZE % 2 == 1 && SIZE >= 5 && SIZE <= 21,
                     "sbm_prefilter_norm: SIZE must be odd and 5 .. 21")
        `SBM_REQUIRE(g_bad_lat, sbm_lat_pf(2, SIZE) == 4 + LT + 2 + LT + 5,
                     "sbm_prefilter_norm: sbm_lat_pf does not match the module's stages")
    endgenerate

    // ---- stages 1 .. 3: the step, and the column's older rows and edge rows from the line buffer (its two
    // output registers: three steps); the row's borders beside them
    reg [XW-1:0] xi1, xi2, xi3, xi4;
    reg [15:0]   pix1, pix2, pix3;
    reg          first1, last1, first2, last2, first3, last3;
    reg [1:0]    tl1, tl2, tl3, tl4;      // {st_tail0, st_tail}
    reg [5:0]    cap1, cap2, cap3;
    wire [WW-1:0] rdata;
    reg  [WW-1:0] wb4;
    always @(posedge clk) if (en) begin
        xi1 <= st_xi; pix1 <= st_pix; first1 <= st_first; last1 <= st_last; cap1 <= st_cap;
        xi2 <= xi1; pix2 <= pix1; first2 <= first1; last2 <= last1; cap2 <= cap1;
        xi3 <= xi2; pix3 <= pix2; first3 <= first2; last3 <= last2; cap3 <= cap2;
        tl1 <= {st_tail0, st_tail}; tl2 <= tl1; tl3 <= tl2; tl4 <= tl3;
    end

    // The row's vertical borders. A row's first step (xi = 0) counts the rows since the frame's row 0 (sf)
    // and since its last row (past, once seen); stage 1 turns them into the taps' masks for the steps of that
    // row, which stage 4 applies (they wait one step in above2 and below2, beside the line buffer's second
    // output register). A tap t (raw row yi - t) of the sum around row yi - PR is above the frame when
    // t > PR + dtop, below it when t < PR - dbot (dtop, dbot: rows to the frame's edges, at most PR). While
    // sf < PR the centre is the frame before's row h - PR + sf: PR - 1 - sf rows above its last row (merged
    // frames) or no pixel (a frame from idle).
    reg [RW-1:0] sf, past;
    reg          seen;
    reg [NT-1:0] above1, below1, above2, below2;
    reg [RW-1:0] dtop, dbot;
    integer t;
    always @(posedge clk) if (en && st_xi == {XW{1'b0}}) begin
        sf   <= st_first ? {RW{1'b0}} : (sf == R_2PR) ? sf : sf + 1'b1;
        seen <= !st_first && (st_last || seen);
        past <= st_last ? {RW{1'b0}} : (past == R_2PR) ? past : past + 1'b1;
    end
    always @* begin
        if (sf < R_PR) begin
            dtop = R_PR;
            dbot = R_PR - 1'b1 - sf;
        end else begin
            dtop = sf - R_PR;                     // (sf saturates at 2 PR)
            dbot = !seen ? R_PR : (past >= R_PR) ? {RW{1'b0}} : R_PR - past;
        end
    end
    always @(posedge clk) if (en)
        for (t = 0; t < NT; t = t + 1) begin
            above1[t] <= (t > PR + {{(32-RW){1'b0}}, dtop});
            below1[t] <= (t + {{(32-RW){1'b0}}, dbot} < PR);
        end
    always @(posedge clk) if (en) begin
        above2 <= above1; below2 <= below1;
    end
    sbm_sdp_ram #(.WIDTH(WW), .DEPTH(MAX_WIDTH), .AW(XW), .OUTREG(2)) u_lines (
        .clk(clk),
        .we(en), .waddr(xi4), .wdata(wb4),
        .re(en), .raddr(st_xi), .rdata(rdata)
    );
    // tap t: raw row yi - t (t = 0 the step's pixel), the edge rows in slots 2 PR and 2 PR + 1
    wire [NT*16-1:0] taps  = {rdata[0 +: (NT-1)*16], pix3};
    wire [15:0]      e_top = rdata[2*PR*16 +: 16];
    wire [15:0]      e_bot = rdata[(2*PR+1)*16 +: 16];

    // ---- stage 4: the taps with the frame's edge rows in place of rows outside it; the word written back
    reg [NT*16-1:0] mt4;
    reg [5:0]       cap4;
    integer k;
    always @(posedge clk) if (en) begin
        for (k = 0; k < NT; k = k + 1)
            mt4[k*16 +: 16] <= above2[k] ? e_top : below2[k] ? e_bot : taps[k*16 +: 16];
        wb4 <= {last3 ? pix3 : e_bot, first3 ? pix3 : e_top, taps[0 +: (NT-1)*16]};
        xi4 <= xi3; cap4 <= cap3;
    end

    // ---- stages 5 .. 4 + LT: the vertical sums; beside them the centre column's pixels (rows y-1, y, y+1)
    // and the column
    reg [NT*8-1:0] mt_l, mt_r;
    always @* for (k = 0; k < NT; k = k + 1) begin
        mt_l[k*8 +: 8] = mt4[k*16 +: 8];
        mt_r[k*8 +: 8] = mt4[k*16 + 8 +: 8];
    end
    wire [CS_W-1:0] cs_l, cs_r;
    sbm_adder_tree #(.N(NT), .IN_W(8), .OUT_W(CS_W)) u_csl (.clk(clk), .en(en), .in(mt_l), .sum(cs_l));
    sbm_adder_tree #(.N(NT), .IN_W(8), .OUT_W(CS_W)) u_csr (.clk(clk), .en(en), .in(mt_r), .sum(cs_r));
    wire [47:0]   pv;         // {up, mid, down} x {right, left}
    wire [XW-1:0] xv;
    wire [5:0]    capv;
    wire [1:0]    tlv;
    sbm_delay #(.WIDTH(48 + XW + 6 + 2), .LAT(LT)) u_dv (
        .clk(clk), .en(en), .d({mt4[(PR+1)*16 +: 16], mt4[PR*16 +: 16], mt4[(PR-1)*16 +: 16], xi4, cap4, tl4}),
        .q({pv, xv, capv, tlv}));

    // ---- stage 5 + LT: the horizontal chain of vertical sums (entry 0: column xv, entry k: k columns
    // before, across the row's end); the centre's pixels; the edge columns' sums, kept at a row's first column
    // (E_left its own, E_right the row before's last)
    reg [NT*2*CS_W-1:0] ch;               // {right, left} sums per entry
    reg [(PR+2)*16-1:0] pm;               // the centre row's pixel of entries 0 .. PR + 1
    reg [31:0]          pud;              // {up, down} of entry PR
    reg [(PR+1)*32-1:0] pud_ch;
    reg [2*CS_W-1:0]    e_left, e_right;
    reg [5:0]           caph;
    // entry k of the chain lies left of the centre's row when xv >= PR and k > xv, right of it when xv < PR
    // and k <= xv (registered with the chain: the masks of its centre); with padding steps past the width
    // (TAILED) right of it when k <= xv - W, which counts from the first padding step (dw)
    reg [NT-1:0]        lm, rm;
    reg [RW:0]          dw;                 // (TAILED) xv - W while past the width, saturating at NT
    initial dw = {(RW+1){1'b0}};
    integer e;
    wire [31:0] xv32 = {{(32-XW){1'b0}}, xv};
    localparam [RW:0] D_NT = NT[RW:0];
    wire [RW:0] dw_now = tlv[1] ? {(RW+1){1'b0}} : (dw == D_NT) ? dw : dw + 1'b1;
    wire [31:0] dw32 = {{(31-RW){1'b0}}, dw_now};
    always @(posedge clk) if (en) begin
        ch <= {ch[0 +: (NT-1)*2*CS_W], cs_r, cs_l};
        pm <= {pm[0 +: (PR+1)*16], pv[16 +: 16]};
        pud_ch <= {pud_ch[0 +: PR*32], pv[32 +: 16], pv[0 +: 16]};
        if (xv == {XW{1'b0}}) e_left <= {cs_r, cs_l};
        if (TAILED != 0 ? tlv[1] : xv == {XW{1'b0}}) e_right <= ch[0 +: 2*CS_W];
        dw <= (TAILED != 0) ? dw_now : {(RW+1){1'b0}};   // (kept at 0 without padding steps)
        for (e = 0; e < NT; e = e + 1) begin
            lm[e] <= (xv32 >= PR) && (xv32 < e);
            rm[e] <= (TAILED != 0) ? (tlv[0] && e <= dw32) : ((xv32 < PR) && (e <= xv32));
        end
        caph <= capv;
    end
    always @* pud = pud_ch[PR*32 +: 32];

    // ---- stage 6 + LT: the window's columns outside the row take its edge columns' sums. The centre is
    // the chain's newest column less PR, or for the first PR columns of a row the row before's column
    // W + xv - PR. The 3 x 3 cross alike, summed over two stages: the pairs {left + right} and {4 centre +
    // up} here, with down beside them; their sum at stage 7 + LT.
    reg [NT*2*CS_W-1:0] hv;
    reg [8:0]           lr_l, lr_r;       // left + right neighbour
    reg [10:0]          cu_l, cu_r;       // 4 centre + up
    reg [15:0]          dn;               // {right, left} down neighbour
    reg [5:0]           capm;
    reg [15:0]          nb_left, nb_right;
    always @* begin
        nb_left  = lm[PR+1] ? pm[PR*16 +: 16] : pm[(PR+1)*16 +: 16];
        nb_right = rm[PR-1] ? pm[PR*16 +: 16] : pm[(PR-1)*16 +: 16];
    end
    always @(posedge clk) if (en) begin
        for (e = 0; e < NT; e = e + 1)
            hv[e*2*CS_W +: 2*CS_W] <= lm[e] ? e_left : rm[e] ? e_right : ch[e*2*CS_W +: 2*CS_W];
        lr_l <= {1'b0, nb_left[7:0]} + {1'b0, nb_right[7:0]};
        lr_r <= {1'b0, nb_left[15:8]} + {1'b0, nb_right[15:8]};
        cu_l <= {1'b0, pm[PR*16 +: 8], 2'd0} + {3'd0, pud[16 +: 8]};
        cu_r <= {1'b0, pm[PR*16 + 8 +: 8], 2'd0} + {3'd0, pud[24 +: 8]};
        dn   <= {pud[8 +: 8], pud[0 +: 8]};
        capm <= caph;
    end
    // ---- stage 7 + LT: the cross, st = 4 centre + up + down + left + right (at most 8 x 255)
    reg [11:0] st_l, st_r;
    reg [5:0]  caps;
    always @(posedge clk) if (en) begin
        st_l <= {1'b0, cu_l} + {3'd0, lr_l} + {4'd0, dn[7:0]};
        st_r <= {1'b0, cu_r} + {3'd0, lr_r} + {4'd0, dn[15:8]};
        caps <= capm;
    end

    // ---- stages 7 + LT .. 6 + 2 LT: the box
    reg [NT*CS_W-1:0] hv_l, hv_r;
    always @* for (e = 0; e < NT; e = e + 1) begin
        hv_l[e*CS_W +: CS_W] = hv[e*2*CS_W +: CS_W];
        hv_r[e*CS_W +: CS_W] = hv[e*2*CS_W + CS_W +: CS_W];
    end
    wire [BX_W-1:0] box_l, box_r;
    sbm_adder_tree #(.N(NT), .IN_W(CS_W), .OUT_W(BX_W)) u_bxl (.clk(clk), .en(en), .in(hv_l), .sum(box_l));
    sbm_adder_tree #(.N(NT), .IN_W(CS_W), .OUT_W(BX_W)) u_bxr (.clk(clk), .en(en), .in(hv_r), .sum(box_r));
    wire [11:0] stb_l, stb_r;
    wire [5:0]  capb;
    sbm_delay #(.WIDTH(30), .LAT(LT - 1)) u_dst (.clk(clk), .en(en), .d({st_r, st_l, caps}),
                                                .q({stb_r, stb_l, capb}));

    // ---- stages 7 + 2 LT and 8 + 2 LT: the constant products
    // (each product in LUT adders over two registered stages, sbm_const_mul: on 5e276f6 with d097b2f's
    // changes, A-norm-all's worst path ran the box -> 21 tiles -> a DSP multiplier -> 13 tiles -> its
    // register, 6.91 ns; a fabric product sits beside its operand)
    wire [PW_W-1:0] a_l, a_r, b_l, b_r;
    reg [5:0]       capp0, capp;
    sbm_const_mul #(.IN_W(12), .OUT_W(PW_W), .C(SG)) u_mgl (.clk(clk), .en(en), .x(stb_l), .q(a_l));
    sbm_const_mul #(.IN_W(12), .OUT_W(PW_W), .C(SG)) u_mgr (.clk(clk), .en(en), .x(stb_r), .q(a_r));
    sbm_const_mul #(.IN_W(BX_W), .OUT_W(PW_W), .C(SS)) u_msl (.clk(clk), .en(en), .x(box_l), .q(b_l));
    sbm_const_mul #(.IN_W(BX_W), .OUT_W(PW_W), .C(SS)) u_msr (.clk(clk), .en(en), .x(box_r), .q(b_r));
    always @(posedge clk) if (en) begin
        capp0 <= capb; capp <= capp0;
    end

    // ---- stage 9 + 2 LT: val = (a - b) >> 10, signed (|val| < 2^(PW_W-10))
    localparam integer VW = PW_W - 10 + 1;
    reg signed [VW-1:0] v_l, v_r;
    reg [5:0]           capv2;
    /* verilator lint_off UNUSEDSIGNAL */
    wire signed [PW_W:0] dif_l = $signed({1'b0, a_l}) - $signed({1'b0, b_l});   // bits 9:0 shifted out
    wire signed [PW_W:0] dif_r = $signed({1'b0, a_r}) - $signed({1'b0, b_r});
    /* verilator lint_on UNUSEDSIGNAL */
    always @(posedge clk) if (en) begin
        v_l <= dif_l[PW_W:10];
        v_r <= dif_r[PW_W:10];
        capv2 <= capp;
    end

    // ---- stage 10 + 2 LT: the clamp's compares and val + cap, side by side
    reg       gt_l, gt_r, lt_l, lt_r;
    reg [7:0] s_l, s_r, cap2x;
    wire signed [VW-1:0] lim  = $signed({{(VW-6){1'b0}}, capv2});
    wire signed [VW-1:0] nlim = -lim;
    always @(posedge clk) if (en) begin
        gt_l <= v_l > lim;  lt_l <= v_l < nlim;
        gt_r <= v_r > lim;  lt_r <= v_r < nlim;
        s_l <= v_l[7:0] + {2'd0, capv2};
        s_r <= v_r[7:0] + {2'd0, capv2};
        cap2x <= {1'b0, capv2, 1'b0};
    end

    // ---- stage 11 + 2 LT: 2 cap, 0 or val + cap
    always @(posedge clk) if (en) begin
        q[7:0]  <= gt_l ? cap2x : lt_l ? 8'd0 : s_l;
        q[15:8] <= gt_r ? cap2x : lt_r ? 8'd0 : s_r;
    end
endmodule
`default_nettype wire
