// sbm_output: the output raster. For every frame descriptor (width, height) it emits exactly
// width x height beats in raster order on an AXI4-Stream video port (tuser = start of frame, tlast = end
// of line): pixels inside OpenCV's valid region [NDISP-1+R, W-R) x [R, H-R) are taken in order from the
// result FIFO, all others are the constant INVALID word, emitted as soon as the port is ready (so the
// bottom border rows never wait for more input). Registered outputs; one beat per clock.
`default_nettype none
module sbm_output #(
    parameter integer DIM_W = 12,
    parameter integer NDISP = 64,
    parameter integer BLOCK = 9,
    parameter integer DW    = 16,
    parameter [DW-1:0] INVALID = {DW{1'b1}}
) (
    input  wire             clk,
    input  wire             rst,
    input  wire             desc_push,
    input  wire [DIM_W-1:0] desc_w,
    input  wire [DIM_W-1:0] desc_h,
    output wire             desc_full,
    input  wire [DW-1:0]    res_data,
    input  wire             res_empty,
    output wire             res_pop,
    output reg  [DW-1:0]    m_tdata,
    output reg              m_tvalid,
    input  wire             m_tready,
    output reg              m_tuser,
    output reg              m_tlast,
    output wire             busy
);
    localparam integer R  = BLOCK / 2;
    localparam integer X0 = NDISP - 1 + R;
    localparam [DIM_W:0] X0_E = X0[DIM_W:0];
    localparam [DIM_W:0] R_E  = R[DIM_W:0];

    wire [2*DIM_W-1:0] desc_q;
    wire               desc_empty;
    /* verilator lint_off UNUSEDSIGNAL */
    wire [1:0]         desc_count;   // not needed: full/empty suffice
    /* verilator lint_on UNUSEDSIGNAL */
    reg                active;
    wire               desc_pop = !active && !desc_empty;
    sbm_fifo #(.WIDTH(2 * DIM_W), .DEPTH(2), .AW(1)) u_desc (
        .clk(clk), .rst(rst),
        .wr_en(desc_push), .wr_data({desc_h, desc_w}),
        .rd_en(desc_pop), .rd_data(desc_q),
        .empty(desc_empty), .full(desc_full), .count(desc_count));

    // Whether (xo, yo) is inside the valid region, kept as two registered flags (column, row) that are
    // computed for the next position, so the FIFO pop does not wait for adders and comparators.
    reg [DIM_W-1:0] xo, yo, ow, oh;
    reg             xin, yin;
    wire [DIM_W:0]  xn_e = {1'b0, xo} + 1'b1, yn_e = {1'b0, yo} + 1'b1;
    wire xin_next = (xn_e >= X0_E) && (xn_e + R_E < {1'b0, ow});
    wire yin_next = (yn_e >= R_E) && (yn_e + R_E < {1'b0, oh});
    wire interior = xin && yin;
    wire load     = !m_tvalid || m_tready;
    wire emit     = active && load && (!interior || !res_empty);
    assign res_pop = emit && interior;
    assign busy    = active || !desc_empty;

    wire last_x = (xo == ow - 1'b1);
    wire last_y = (yo == oh - 1'b1);

    always @(posedge clk) begin
        if (rst) begin
            active <= 1'b0; m_tvalid <= 1'b0; m_tuser <= 1'b0; m_tlast <= 1'b0; m_tdata <= {DW{1'b0}};
            xo <= 0; yo <= 0; ow <= 0; oh <= 0; xin <= 1'b0; yin <= 1'b0;
        end else begin
            if (desc_pop) begin
                active <= 1'b1; xo <= 0; yo <= 0;
                xin <= 1'b0; yin <= 1'b0;                 // column 0 < X0 and row 0 < R
                ow <= desc_q[DIM_W-1:0]; oh <= desc_q[2*DIM_W-1:DIM_W];
            end
            if (load) m_tvalid <= emit;
            if (emit) begin
                m_tdata <= interior ? res_data : INVALID;
                m_tuser <= (xo == 0) && (yo == 0);
                m_tlast <= last_x;
                if (last_x) begin
                    xo <= 0;
                    yo <= yo + 1'b1;
                    xin <= 1'b0;
                    yin <= yin_next;
                    if (last_y) active <= 1'b0;
                end else begin
                    xo <= xo + 1'b1;
                    xin <= xin_next;
                end
            end
        end
    end
endmodule
`default_nettype wire
