// joint_layout.cpp — holds joint_layout.h, which joint_update.S reads, to the classes it describes.
// Only compile-time checks: nothing here ends up in the image.
#include "avr/joint_layout.h"

#include <stddef.h>

#include "core/control/joint.h"

namespace synhand {

struct JointLayout {
#define SYNHAND_AT(type, field, off) static_assert(offsetof(type, field) == (off), #type "::" #field " moved: update joint_layout.h")
  SYNHAND_AT(JointInput, encoder_count, SYNHAND_IN_ENCODER);
  SYNHAND_AT(JointInput, current_adc, SYNHAND_IN_ADC);
  static_assert(SYNHAND_IN_ADC == SYNHAND_IN_ENCODER + 4, "joint_update.S reads the count, then the ADC reading");
  SYNHAND_AT(JointInput, dt_us, SYNHAND_IN_DT);
  SYNHAND_AT(JointInput, current_cap_ma, SYNHAND_IN_CAP);

  SYNHAND_AT(Joint, cap_q16_, SYNHAND_J_CAP_Q16);
  SYNHAND_AT(Joint, pos_, SYNHAND_J_POS);
  SYNHAND_AT(Joint, target_pos_, SYNHAND_J_TARGET_POS);
  SYNHAND_AT(Joint, target_tau_, SYNHAND_J_TARGET_TAU);
  SYNHAND_AT(Joint, shaped_tau_, SYNHAND_J_SHAPED_TAU);
  SYNHAND_AT(Joint, tau_current_ma_, SYNHAND_J_TAU_CURRENT);
  SYNHAND_AT(Joint, i_target_ma_, SYNHAND_J_I_TARGET);
  SYNHAND_AT(Joint, i_abs_ma_, SYNHAND_J_I_ABS);
  SYNHAND_AT(Joint, pwm_, SYNHAND_J_PWM);
  SYNHAND_AT(Joint, dir_, SYNHAND_J_DIR);
  SYNHAND_AT(Joint, mode_, SYNHAND_J_MODE);
  SYNHAND_AT(Joint, flags_, SYNHAND_J_FLAGS);
  SYNHAND_AT(Joint, steady_, SYNHAND_J_STEADY);
  SYNHAND_AT(Joint, zero_count_, SYNHAND_J_ZERO_COUNT);
  SYNHAND_AT(Joint, pos_per_count_q16_, SYNHAND_J_POS_PER_COUNT);
  SYNHAND_AT(Joint, count_lim_, SYNHAND_J_COUNT_LIM);
  SYNHAND_AT(Joint, zero_frac_, SYNHAND_J_ZERO_FRAC);
  SYNHAND_AT(Joint, pos_min_, SYNHAND_J_POS_MIN);
  SYNHAND_AT(Joint, pos_max_, SYNHAND_J_POS_MAX);
  SYNHAND_AT(Joint, fold_q16_, SYNHAND_J_FOLD_Q16);
  SYNHAND_AT(Joint, deadband_, SYNHAND_J_DEADBAND);
  SYNHAND_AT(Joint, limit_ma_, SYNHAND_J_LIMIT_MA);
  SYNHAND_AT(Joint, regulate_capped_ma_, SYNHAND_J_REGULATE_CAPPED);
  SYNHAND_AT(Joint, pwm_limit_, SYNHAND_J_PWM_LIMIT);
  SYNHAND_AT(Joint, dt_nom_us_, SYNHAND_J_DT_NOM);
  SYNHAND_AT(Joint, reversed_, SYNHAND_J_REVERSED);
  SYNHAND_AT(Joint, pos_pid_, SYNHAND_J_POS_PID);
  SYNHAND_AT(Joint, cur_pid_, SYNHAND_J_CUR_PID);
  SYNHAND_AT(Joint, filter_, SYNHAND_J_FILTER);
  static_assert(SYNHAND_J_REVERSED <= 63, "the Joint's own fields must stay within ldd's 63 bytes");

  SYNHAND_AT(Pid, kp_, SYNHAND_P_KP);
  SYNHAND_AT(Pid, ki_, SYNHAND_P_KI);
  SYNHAND_AT(Pid, kd_, SYNHAND_P_KD);
  SYNHAND_AT(Pid, integ_q16_, SYNHAND_P_INTEG);
  SYNHAND_AT(Pid, pd_q16_, SYNHAND_P_PD);
  SYNHAND_AT(Pid, prev_meas_, SYNHAND_P_PREV);
  SYNHAND_AT(Pid, d_q4_, SYNHAND_P_D_Q4);
  SYNHAND_AT(Pid, d_lim_q4_, SYNHAND_P_D_LIM);
  SYNHAND_AT(Pid, e_lim_p_, SYNHAND_P_E_LIM_P);
  SYNHAND_AT(Pid, e_lim_i_, SYNHAND_P_E_LIM_I);
  SYNHAND_AT(Pid, e_lim_pi_, SYNHAND_P_E_LIM_PI);
  SYNHAND_AT(Pid, out_min_, SYNHAND_P_OUT_MIN);
  SYNHAND_AT(Pid, out_max_, SYNHAND_P_OUT_MAX);
  SYNHAND_AT(Pid, out_, SYNHAND_P_OUT);
  SYNHAND_AT(Pid, integ_frac_, SYNHAND_P_FRAC);
  SYNHAND_AT(Pid, d_shift_, SYNHAND_P_D_SHIFT);
  SYNHAND_AT(Pid, d_alpha_q8_, SYNHAND_P_D_ALPHA);
  SYNHAND_AT(Pid, has_d_, SYNHAND_P_HAS_D);
  SYNHAND_AT(Pid, d_clamp_, SYNHAND_P_D_CLAMP);
  SYNHAND_AT(Pid, has_prev_, SYNHAND_P_HAS_PREV);
  SYNHAND_AT(Gain16, m, 0);
  SYNHAND_AT(Gain16, k, 2);

  SYNHAND_AT(CurrentFilter, y_q6_, SYNHAND_F_Y);
  SYNHAND_AT(CurrentFilter, round_up_, SYNHAND_F_ROUND_UP);
  SYNHAND_AT(CurrentFilter, round_dn_, SYNHAND_F_ROUND_DN);
  SYNHAND_AT(CurrentFilter, alpha_q8_, SYNHAND_F_ALPHA);
#undef SYNHAND_AT

  static_assert(JOINT_FLAG_AT_LIMIT < 0x80 && JOINT_FLAG_PWM_SATURATED < 0x80, "bit 7 of the flags is joint_update.S's own mark");
  static_assert(sizeof(int16_t) == 2 && sizeof(int32_t) == 4 && sizeof(bool) == 1, "the AVR's sizes");
  static_assert(JOINT_TORQUE == SYNHAND_MODE_TORQUE, "modes");
  static_assert(JOINT_FLAG_CURRENT_LIMITED == SYNHAND_FLAG_CURRENT_LIMITED && JOINT_FLAG_OVERCURRENT == SYNHAND_FLAG_OVERCURRENT && JOINT_FLAG_TORQUE_SHAPED == SYNHAND_FLAG_TORQUE_SHAPED &&
                    JOINT_FLAG_PWM_SATURATED == SYNHAND_FLAG_PWM_SATURATED,
                "flags");
};

}  // namespace synhand
