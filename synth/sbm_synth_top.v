// sbm_synth_top: synthesis-only wrapper (bench/, not part of the core) for `make synth`. It puts
// stereo_bm_core between two register stages on every input and output, as the core sits in a system
// between other logic, so that nextpnr's Fmax is the core's register-to-register speed and not the delay
// from the package pins, which are spread around the die, to logic placed anywhere.
`default_nettype none
module sbm_synth_top #(
    parameter integer MAX_WIDTH = 640,
    parameter integer NDISP     = 64,
    parameter integer BLOCK     = 9,
    parameter integer PREFILTER = 1,
    parameter integer INCREMENTAL = 1
) (
    input  wire        clk,
    input  wire        rst,
    input  wire [15:0] s_axis_tdata,
    input  wire        s_axis_tvalid,
    output wire        s_axis_tready,
    input  wire        s_axis_tuser,
    input  wire        s_axis_tlast,
    output wire [31:0] m_axis_tdata,
    output wire        m_axis_tvalid,
    input  wire        m_axis_tready,
    output wire        m_axis_tuser,
    output wire        m_axis_tlast,
    input  wire [11:0] cfg_width,
    input  wire [11:0] cfg_height,
    input  wire [5:0]  cfg_cap,
    input  wire [15:0] cfg_texture,
    input  wire [7:0]  cfg_uniqueness,
    input  wire [23:0] cfg_fb,
    input  wire        err_clear,
    output wire [4:0]  status_err,
    output wire        busy
);
    localparam integer IW = 16 + 3 + 1 + 12 + 12 + 6 + 16 + 8 + 24 + 1 + 1;   // inputs, rst included
    localparam integer OW = 1 + 32 + 3 + 5 + 1;                               // outputs
    reg  [IW-1:0] in1, in2;
    reg  [OW-1:0] out1, out2;
    wire [OW-1:0] core_out;
    always @(posedge clk) begin
        in1  <= {rst, s_axis_tdata, s_axis_tvalid, s_axis_tuser, s_axis_tlast, m_axis_tready, cfg_width,
                 cfg_height, cfg_cap, cfg_texture, cfg_uniqueness, cfg_fb, err_clear};
        in2  <= in1;
        out1 <= core_out;
        out2 <= out1;
    end
    assign {s_axis_tready, m_axis_tdata, m_axis_tvalid, m_axis_tuser, m_axis_tlast, status_err, busy} = out2;

    wire        c_rst = in2[IW-1];
    wire [15:0] c_tdata = in2[IW-2 -: 16];
    wire        c_tvalid = in2[IW-18], c_tuser = in2[IW-19], c_tlast = in2[IW-20], c_oready = in2[IW-21];
    wire [11:0] c_w = in2[IW-22 -: 12], c_h = in2[IW-34 -: 12];
    wire [5:0]  c_cap = in2[IW-46 -: 6];
    wire [15:0] c_tex = in2[IW-52 -: 16];
    wire [7:0]  c_uq = in2[IW-68 -: 8];
    wire [23:0] c_fb = in2[IW-76 -: 24];
    wire        c_clr = in2[0];

    stereo_bm_core #(.MAX_WIDTH(MAX_WIDTH), .NDISP(NDISP), .BLOCK(BLOCK), .PREFILTER(PREFILTER),
                     .INCREMENTAL(INCREMENTAL)) u_core (
        .clk(clk), .rst(c_rst),
        .s_axis_tdata(c_tdata), .s_axis_tvalid(c_tvalid), .s_axis_tready(core_out[OW-1]),
        .s_axis_tuser(c_tuser), .s_axis_tlast(c_tlast),
        .m_axis_tdata(core_out[OW-2 -: 32]), .m_axis_tvalid(core_out[8]), .m_axis_tready(c_oready),
        .m_axis_tuser(core_out[7]), .m_axis_tlast(core_out[6]),
        .cfg_width(c_w), .cfg_height(c_h), .cfg_cap(c_cap), .cfg_texture(c_tex), .cfg_uniqueness(c_uq),
        .cfg_fb(c_fb), .err_clear(c_clr), .status_err(core_out[5:1]), .busy(core_out[0]));
endmodule
`default_nettype wire

// sbm_synth_axil_top: the same for stereo_bm_axil (the AXI4-Lite top), two register stages on every port,
// so that `make synth CONFIG=A-axil` against CONFIG=A gives the register interface's cost and its Fmax.
`default_nettype none
module sbm_synth_axil_top #(
    parameter integer MAX_WIDTH = 640,
    parameter integer NDISP     = 64,
    parameter integer BLOCK     = 9,
    parameter integer PREFILTER = 1,
    parameter integer INCREMENTAL = 1
) (
    input  wire        clk,
    input  wire [91:0] pins_in,      // rst, the AXI4-Lite master's signals, s_axis_*, m_axis_tready
    output wire [78:0] pins_out      // the AXI4-Lite slave's signals, s_axis_tready, m_axis_*, irq
);
    reg [91:0] in1, in2;
    reg [78:0] out1, out2;
    wire [78:0] top_out;
    always @(posedge clk) begin
        in1 <= pins_in;  in2 <= in1;
        out1 <= top_out; out2 <= out1;
    end
    assign pins_out = out2;
    stereo_bm_axil #(.MAX_WIDTH(MAX_WIDTH), .NDISP(NDISP), .BLOCK(BLOCK), .PREFILTER(PREFILTER),
                     .INCREMENTAL(INCREMENTAL)) u_top (
        .clk(clk), .rst(in2[91]),
        .s_axil_awaddr(in2[90:79]), .s_axil_awprot(in2[78:76]), .s_axil_awvalid(in2[75]),
        .s_axil_awready(top_out[78]),
        .s_axil_wdata(in2[74:43]), .s_axil_wstrb(in2[42:39]), .s_axil_wvalid(in2[38]), .s_axil_wready(top_out[77]),
        .s_axil_bresp(top_out[76:75]), .s_axil_bvalid(top_out[74]), .s_axil_bready(in2[37]),
        .s_axil_araddr(in2[36:25]), .s_axil_arprot(in2[24:22]), .s_axil_arvalid(in2[21]),
        .s_axil_arready(top_out[73]),
        .s_axil_rdata(top_out[72:41]), .s_axil_rresp(top_out[40:39]), .s_axil_rvalid(top_out[38]),
        .s_axil_rready(in2[20]),
        .s_axis_tdata(in2[19:4]), .s_axis_tvalid(in2[3]), .s_axis_tready(top_out[37]), .s_axis_tuser(in2[2]),
        .s_axis_tlast(in2[1]),
        .m_axis_tdata(top_out[36:5]), .m_axis_tvalid(top_out[4]), .m_axis_tready(in2[0]),
        .m_axis_tuser(top_out[3]), .m_axis_tlast(top_out[2]), .m_axis_teof(top_out[1]), .irq(top_out[0]));
endmodule
`default_nettype wire
