// axil_smoke_tb: a self-checking plain-Verilog testbench of stereo_bm_axil for the FuseSoC simulation target
// (stereo_bm.core, target sim): after reset it reads the ID and BUILD registers over AXI4-Lite, writes and
// reads back a setting, and ends with "PASS" or "FAIL" ($finish). The full verification of the wrapper is the
// cocotb testbench (tb/benches/axil.py).
`timescale 1ns/1ps
`default_nettype none
module axil_smoke_tb;
`include "stereo_bm_regs.vh"
    localparam integer NDISP = 16, BLOCK = 5;
    reg clk = 1'b0, rst = 1'b1;
    always #5 clk = ~clk;
    reg  [11:0] awaddr = 0, araddr = 0;
    reg  [31:0] wdata = 0;
    reg         awvalid = 1'b0, wvalid = 1'b0, arvalid = 1'b0;
    wire        awready, wready, bvalid, arready, rvalid, irq;
    wire [31:0] rdata;
    wire [1:0]  bresp, rresp;
    wire [31:0] m_data;
    wire        s_ready, m_valid, m_user, m_last, m_eof, m_near, rec_valid, rec_last;
    wire [127:0] rec_data;
    integer     errors = 0;

    stereo_bm_axil #(.MAX_WIDTH(64), .NDISP(NDISP), .BLOCK(BLOCK)) dut (
        .clk(clk), .rst(rst),
        .s_axil_awaddr(awaddr), .s_axil_awprot(3'd0), .s_axil_awvalid(awvalid), .s_axil_awready(awready),
        .s_axil_wdata(wdata), .s_axil_wstrb(4'hF), .s_axil_wvalid(wvalid), .s_axil_wready(wready),
        .s_axil_bresp(bresp), .s_axil_bvalid(bvalid), .s_axil_bready(1'b1),
        .s_axil_araddr(araddr), .s_axil_arprot(3'd0), .s_axil_arvalid(arvalid), .s_axil_arready(arready),
        .s_axil_rdata(rdata), .s_axil_rresp(rresp), .s_axil_rvalid(rvalid), .s_axil_rready(1'b1),
        .s_axis_tdata(16'd0), .s_axis_tvalid(1'b0), .s_axis_tready(s_ready), .s_axis_tuser(1'b0),
        .s_axis_tlast(1'b0), .m_axis_tdata(m_data), .m_axis_tvalid(m_valid), .m_axis_tready(1'b1),
        .m_axis_tuser(m_user), .m_axis_tlast(m_last), .m_axis_teof(m_eof), .m_axis_tnear(m_near),
        .m_rec_tdata(rec_data), .m_rec_tvalid(rec_valid), .m_rec_tready(1'b1), .m_rec_tlast(rec_last), .irq(irq));

    task automatic read_reg(input [11:0] addr, output [31:0] value);
        begin
            @(posedge clk) begin araddr <= addr; arvalid <= 1'b1; end
            @(posedge clk) while (!arready) @(posedge clk);
            arvalid <= 1'b0;
            while (!rvalid) @(posedge clk);
            value = rdata;
        end
    endtask
    task automatic write_reg(input [11:0] addr, input [31:0] value);
        begin
            @(posedge clk) begin awaddr <= addr; wdata <= value; awvalid <= 1'b1; wvalid <= 1'b1; end
            @(posedge clk) while (!awready) @(posedge clk);
            awvalid <= 1'b0; wvalid <= 1'b0;
            while (!bvalid) @(posedge clk);
        end
    endtask
    task automatic check_eq(input [31:0] got, input [31:0] want, input [8*16-1:0] what);
        if (got !== want) begin
            $display("FAIL: %0s = %h, expected %h", what, got, want);
            errors = errors + 1;
        end
    endtask

    reg [31:0] v;
    initial begin
        repeat (4) @(posedge clk);
        rst <= 1'b0;
        repeat (2) @(posedge clk);
        read_reg(SBM_REG_ID, v);
        check_eq(v[SBM_REG_ID_MAGIC_LSB +: SBM_REG_ID_MAGIC_W], 32'h5342, "ID.MAGIC");
        read_reg(SBM_REG_BUILD, v);
        check_eq(v[SBM_REG_BUILD_NDISP_LSB +: SBM_REG_BUILD_NDISP_W], NDISP, "BUILD.NDISP");
        read_reg(SBM_REG_CAP, v);
        check_eq(v, SBM_REG_CAP_RESET, "CAP reset");
        write_reg(SBM_REG_WIDTH, 32'd40);
        read_reg(SBM_REG_WIDTH, v);
        check_eq(v, 32'd40, "WIDTH");
        if (errors == 0) $display("PASS");
        $finish;
    end
endmodule
`default_nettype wire
