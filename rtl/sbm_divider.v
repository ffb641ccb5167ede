// sbm_divider: fully pipelined unsigned saturating divider, one quotient per enabled clock.
//   quo = floor(num / den), or all ones (2**QW - 1) when the quotient does not fit QW bits or den = 0.
// Restoring division, one quotient bit per stage: stage 0 registers the operands and the saturation test
// (num >= den * 2**QW); stages 1..QW each decide one bit, most significant first, shifted in at the bottom
// of the quotient, so that each compare's carry chain drives a flip-flop's data input (a bit set in place
// would map to a flip-flop's synchronous set, a slower path on ECP5).
// Latency: QW + 1 enabled clocks. The side-band input `tag` travels with its operands (e.g. a valid flag).
`default_nettype none
module sbm_divider #(
    parameter integer NW = 30,   // dividend width
    parameter integer DW = 17,   // divisor width
    parameter integer QW = 16,   // quotient width
    parameter integer TW = 1     // side-band width
) (
    input  wire          clk,
    input  wire          en,
    input  wire [NW-1:0] num,
    input  wire [DW-1:0] den,
    input  wire [TW-1:0] tag_in,
    output wire [QW-1:0] quo,
    output wire [TW-1:0] tag_out
);
    localparam integer RW = NW + 1;          // remainder width (compare against den << i without overflow)
    localparam integer XW = DW + QW + 1;     // width of den << QW
    localparam integer CW = (RW > XW) ? RW : XW;

    reg [RW-1:0] r   [0:QW];
    reg [DW-1:0] d   [0:QW];
    reg [QW-1:0] q   [0:QW];
    reg          sat [0:QW];
    reg [TW-1:0] tg  [0:QW];

    wire [CW-1:0] num_c = {{(CW-NW){1'b0}}, num};
    wire [CW-1:0] lim_c = {{(CW-DW){1'b0}}, den} << QW;

    integer i;
    always @(posedge clk) if (en) begin
        r[0]   <= {1'b0, num};
        d[0]   <= den;
        q[0]   <= {QW{1'b0}};
        sat[0] <= (den == {DW{1'b0}}) || (num_c >= lim_c);
        tg[0]  <= tag_in;
        for (i = 1; i <= QW; i = i + 1) begin
            // bit QW-i: subtract den << (QW-i) if it fits
            if ({{(CW-RW){1'b0}}, r[i-1]} >= ({{(CW-DW){1'b0}}, d[i-1]} << (QW - i))) begin
                r[i] <= r[i-1] - ({{(RW-DW){1'b0}}, d[i-1]} << (QW - i));
                q[i] <= (q[i-1] << 1) | {{(QW-1){1'b0}}, 1'b1};
            end else begin
                r[i] <= r[i-1];
                q[i] <= q[i-1] << 1;
            end
            d[i]   <= d[i-1];
            sat[i] <= sat[i-1];
            tg[i]  <= tg[i-1];
        end
    end

    assign quo     = sat[QW] ? {QW{1'b1}} : q[QW];
    assign tag_out = tg[QW];
endmodule
`default_nettype wire
