// sbm_window: line buffers and prefilter. For every step (one raster position of the input, or a padding /
// flush position) it delivers the prefiltered column stack of both views:
//   lp[j], rp[j], j = 0..BLOCK-1  =  Lp/Rp(row yi - 1 - j, column xi - 1)
// i.e. the BLOCK window rows of centre row yi - BLOCK/2 - 1 at column xi - 1 (j = 0 is the bottom row).
//
// Raw rows yi .. yi-BLOCK-1 are kept as one (BLOCK+1) x 16-bit word per column in a simple dual-port RAM
// (read column xi, written back two steps later shifted by one row, from the stack's register, so that no
// block-RAM output runs straight into a block-RAM input; a row has at least 4 columns, so a column is
// written back before it is read again), plus a 3-column history register.
// PREFILTER = 1 (xsobel): clamp(horizontal Sobel, -cap, cap) + cap in [0, 2*cap], with OpenCV's borders as
// flagged by the step generator: top = row -1 reads row 1, bot = row H reads row H-2, botc = the last row
// is the constant cap (odd height); columns 0 and W-1 (steps at xi = 0, 1, and the step flagged st_cend:
// column W - 1 of a row with steps past its width) are the constant cap.
// PREFILTER = 0 (none): the raw 8-bit pixels; PREFILTER = 2 (normalized): the pixels as they come, already
// prefiltered (sbm_prefilter_norm, in front of the window).
//
// Latency: SBM_LAT_W enabled clocks (sbm_pipeline.vh) from a step to lp/rp (the rows' horizontal differences, their Sobel sums,
// the clamp's compares and its multiplexer are registered apart).
// Throughput: one column per enabled clock.
`default_nettype none
module sbm_window #(
    parameter integer MAX_WIDTH = 640,
    parameter integer XW        = 10,
    parameter integer BLOCK     = 9,
    parameter integer PREFILTER = 1,
    parameter integer PW        = 7     // prefiltered pixel width: 7 (xsobel, <= 126) or 8 (none)
) (
    input  wire                clk,
    input  wire                en,
    input  wire [XW-1:0]       st_xi,
    input  wire [15:0]         st_pix,   // {right, left}
    input  wire                st_top,
    input  wire                st_bot,
    input  wire                st_botc,
    input  wire                st_cend,  // the step carries column W - 1 (a row with steps past its width)
    input  wire [5:0]          st_cap,
    output reg  [BLOCK*PW-1:0] lp,
    output reg  [BLOCK*PW-1:0] rp
);
    localparam integer ROWS = BLOCK + 2;          // raw rows yi .. yi-BLOCK-1
    localparam integer WW   = (BLOCK + 1) * 16;   // line-buffer word: rows yi-1 .. yi-BLOCK-1

    // ---- stage 1: the step, and the read of the older rows at its column
    reg [XW-1:0] xi1;
    reg [15:0]   pix1;
    reg          top1, bot1, botc1, cend1;
    reg [5:0]    cap1;
    wire [WW-1:0] rdata;
    always @(posedge clk) if (en) begin
        xi1 <= st_xi; pix1 <= st_pix; top1 <= st_top; bot1 <= st_bot; botc1 <= st_botc; cap1 <= st_cap;
        cend1 <= st_cend;
    end

    wire [ROWS*16-1:0] stack = {rdata, pix1};     // stack[k] = raw row yi - k

    // ---- stage 2: three columns of the raw stack (xi, xi-1, xi-2); h0, the stack registered, is written
    // back at its column xi2
    reg [ROWS*16-1:0] h0, h1, h2;
    reg [XW-1:0]      xi2;
    reg               top2, bot2, botc2, colc2;
    reg [5:0]         cap2;
    sbm_sdp_ram #(.WIDTH(WW), .DEPTH(MAX_WIDTH), .AW(XW)) u_lines (
        .clk(clk),
        .we(en), .waddr(xi2), .wdata(h0[WW-1:0]),
        .re(en), .raddr(st_xi), .rdata(rdata)
    );
    always @(posedge clk) if (en) begin
        h0 <= stack; h1 <= h0; h2 <= h1; xi2 <= xi1;
        top2 <= top1; bot2 <= bot1; botc2 <= botc1; cap2 <= cap1;
        colc2 <= (xi1 < 2) || cend1;
    end

    // ---- stage 3: each raw row's horizontal difference, column x+1 - column x-1 (xsobel), or the raw
    // centre pixels (none)
    reg [2*ROWS*9-1:0]   dif3;      // {right, left} x ROWS rows of 9-bit signed differences
    reg [2*BLOCK*8-1:0]  raw3;
    reg                  top3, bot3, colc3, botc3;
    reg [5:0]            cap3;
    integer k, v;
    always @(posedge clk) if (en) begin
        for (k = 0; k < ROWS; k = k + 1)
            for (v = 0; v < 2; v = v + 1)
                dif3[(v*ROWS + k)*9 +: 9] <= {1'b0, h0[k*16 + 8*v +: 8]} - {1'b0, h2[k*16 + 8*v +: 8]};
        for (k = 0; k < BLOCK; k = k + 1)
            for (v = 0; v < 2; v = v + 1)
                raw3[(v*BLOCK + k)*8 +: 8] <= h1[(k+1)*16 + 8*v +: 8];
        top3 <= top2; bot3 <= bot2; colc3 <= colc2; botc3 <= botc2; cap3 <= cap2;
    end
    // ---- stage 3b: the Sobel sums: above + 2 centre + below, with the borders' reflected rows
    function signed [11:0] sobel(input [8:0] a, input [8:0] c, input [8:0] b);
        sobel = $signed({{3{a[8]}}, a}) + ($signed({{3{c[8]}}, c}) <<< 1) + $signed({{3{b[8]}}, b});
    endfunction
    reg [2*BLOCK*12-1:0] g_n;     // {right, left} x BLOCK rows of 12-bit signed sums (or raw pixels)
    // The reflected rows are chosen by a two-way multiplexer between constant part-selects: a variable
    // row index here is an address computation that synthesis may map to a multiplier.
    integer j, s;
    reg [8:0] d_above, d_below;
    always @* begin
        g_n = {2*BLOCK*12{1'b0}};
        for (j = 0; j < BLOCK; j = j + 1) begin
            for (s = 0; s < 2; s = s + 1) begin          // s = 0: left view (bits 7:0), 1: right (15:8)
                // row above: row j + 2, or row j when row -1 reflects to row 1 (top of the frame)
                d_above = (j == BLOCK - 1 && top3) ? dif3[(s*ROWS + j)*9 +: 9] : dif3[(s*ROWS + j + 2)*9 +: 9];
                // row below: row j, or row 2 when row H reflects to row H-2 (bottom of the frame)
                d_below = (j == 0 && bot3) ? dif3[(s*ROWS + 2)*9 +: 9] : dif3[(s*ROWS + j)*9 +: 9];
                if (PREFILTER != 1)
                    g_n[(s*BLOCK + j)*12 +: 12] = {4'd0, raw3[(s*BLOCK + j)*8 +: 8]};
                else
                    g_n[(s*BLOCK + j)*12 +: 12] = sobel(d_above, dif3[(s*ROWS + j + 1)*9 +: 9], d_below);
            end
        end
    end
    reg [2*BLOCK*12-1:0] g3;
    reg                  colc3b, botc3b;
    reg [5:0]            cap3b;
    reg signed [11:0]    lim3, nlim3;      // cap and -cap
    reg [PW-1:0]         cap2x3;           // 2 * cap
    always @(posedge clk) if (en) begin
        g3 <= g_n; colc3b <= colc3; botc3b <= botc3; cap3b <= cap3;
        lim3 <= $signed({6'd0, cap3}); nlim3 <= -$signed({6'd0, cap3});
        cap2x3 <= {{(PW-6){1'b0}}, cap3} << 1;
    end
    // ---- stage 4: clamp(g, -cap, cap) + cap, its parts: the two comparisons and g + cap, side by side on
    // registered operands (xsobel); the raw pixels as they are (none)
    reg [2*BLOCK-1:0]    gt4, lt4;          // g > cap, g < -cap, per row and view ({right, left})
    reg [2*BLOCK*PW-1:0] sum4;              // g + cap (in [0, 2 cap] when neither), or the raw pixel
    reg                  colc4, botc4;
    reg [5:0]            cap4;
    reg [PW-1:0]         cap2x4;
    integer m;
    always @(posedge clk) if (en) begin
        for (m = 0; m < 2 * BLOCK; m = m + 1) begin
            if (PREFILTER != 1) begin
                gt4[m] <= 1'b0;
                lt4[m] <= 1'b0;
                sum4[m*PW +: PW] <= g3[m*12 +: PW];
            end else begin
                gt4[m] <= $signed(g3[m*12 +: 12]) > lim3;
                lt4[m] <= $signed(g3[m*12 +: 12]) < nlim3;
                sum4[m*PW +: PW] <= g3[m*12 +: PW] + lim3[PW-1:0];
            end
        end
        colc4 <= colc3b; botc4 <= botc3b; cap4 <= cap3b; cap2x4 <= cap2x3;
    end

    // ---- stage 5: one multiplexer picks 2 cap, 0 or g + cap, or the constant cap of the borders
    reg [2*BLOCK*PW-1:0] p_n;               // {right, left} x BLOCK rows
    integer n;
    always @* begin
        for (n = 0; n < 2 * BLOCK; n = n + 1) begin
            if (PREFILTER != 1)
                p_n[n*PW +: PW] = sum4[n*PW +: PW];
            else if (colc4 || ((n == 0 || n == BLOCK) && botc4))
                p_n[n*PW +: PW] = {{(PW-6){1'b0}}, cap4};
            else if (gt4[n])
                p_n[n*PW +: PW] = cap2x4;
            else if (lt4[n])
                p_n[n*PW +: PW] = {PW{1'b0}};
            else
                p_n[n*PW +: PW] = sum4[n*PW +: PW];
        end
    end

    always @(posedge clk) if (en) begin
        lp <= p_n[0 +: BLOCK*PW];
        rp <= p_n[BLOCK*PW +: BLOCK*PW];
    end
endmodule
`default_nettype wire
