// sbm_depth: the disparity offset by minDisparity, then depth from it.
//   d = disp + 16 * mind for the decision's int16 disparity disp in 1/16 pixel of the lane offset (-16 =
//   invalid, which becomes OpenCV's invalid value (mind - 1) * 16; mind is two's complement);
//   Z = round(16 * fb / d) = floor((32 * fb + d) / (2 * d)) for a valid d > 0 (16 * fb / d rounded to
//   nearest, halves up), saturating at 65535; an invalid pixel or a disparity <= 0 gives Z = 0 (no depth).
// fb = focal length in pixels x baseline in the depth unit, 24-bit unsigned. The offset has its own register
// stage (with fb and the invalid flag), then one sbm_divider (30-bit dividend, 17-bit divisor, 16-bit
// quotient) behind a register of its operands: the dividend's adder and the divider's saturation compare are
// two carry chains, and fb arrives from a delay line that starts at the input side. Output: {Z[15:0], d[15:0]}.
// Latency: SBM_LAT_Z enabled clocks (sbm_pipeline.vh); one result per enabled clock.
`default_nettype none
module sbm_depth (
    input  wire        clk,
    input  wire        en,
    input  wire [15:0] disp,     // the decision's disparity (lane offset), -16 = invalid
    input  wire [8:0]  mind,     // the pixel's minDisparity (two's complement)
    input  wire [23:0] fb,
    output wire [31:0] result
);
    reg         inv_o;
    reg  [15:0] disp_o;
    reg  [23:0] fb_o;
    always @(posedge clk) if (en) begin
        inv_o  <= disp[15];
        disp_o <= disp + {{3{mind[8]}}, mind, 4'd0};
        fb_o   <= fb;
    end
    reg         pos;
    reg  [29:0] num;
    reg  [15:0] disp_r;
    always @(posedge clk) if (en) begin
        pos    <= !inv_o && !disp_o[15] && (disp_o != 16'd0);
        num    <= {1'b0, fb_o, 5'd0} + {15'd0, disp_o[14:0]};
        disp_r <= disp_o;
    end
    wire [16:0] den = {1'b0, disp_r[14:0], 1'b0};
    wire [15:0] quo;
    wire [16:0] tag;
    sbm_divider #(.NW(30), .DW(17), .QW(16), .TW(17)) u_div (
        .clk(clk), .en(en), .num(num), .den(den), .tag_in({pos, disp_r}), .quo(quo), .tag_out(tag));
    assign result = {tag[16] ? quo : 16'd0, tag[15:0]};
endmodule
`default_nettype wire
