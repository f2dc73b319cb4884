#pragma once
// TEST-ONLY stand-in of the OpenHaptics HD API, written by this project from the public function
// names (docs/reference.md#openhaptics-hd-api). Nothing is copied from the vendor: the numeric
// values of the types and constants here are our own and do not match the SDK's; code that uses the
// names (as the backend does) compiles against either. The scripting side is in
// hd_standin_control.hpp.

#ifdef __cplusplus
extern "C" {
#endif

typedef unsigned int HHD;
typedef unsigned int HDenum;
typedef unsigned int HDerror;
typedef unsigned int HDCallbackCode;
typedef unsigned long HDSchedulerHandle;
typedef unsigned short HDushort;
typedef int HDint;
typedef double HDdouble;
typedef const char* HDstring;

#define HDCALLBACK
typedef HDCallbackCode(HDCALLBACK* HDSchedulerCallback)(void* user_data);

/// Error record returned by hdGetError().
typedef struct {
  HDerror errorCode;
  int internalErrorCode;
  HHD hHD;
} HDErrorInfo;

#ifdef __cplusplus
#define HD_DEFAULT_DEVICE nullptr
#else
#define HD_DEFAULT_DEVICE ((HDstring)0)
#endif
#define HD_INVALID_HANDLE 0xFFFFFFFFu

#define HD_SUCCESS 0x0000u
#define HD_INVALID_INPUT_TYPE 0x0101u
#define HD_COMM_ERROR 0x0302u
#define HD_DEVICE_FAULT 0x0303u
#define HD_DEVICE_ERROR(info) ((info).errorCode != HD_SUCCESS)

#define HD_CALLBACK_DONE 0u
#define HD_CALLBACK_CONTINUE 1u
#define HD_MAX_SCHEDULER_PRIORITY 0xFFFFu
#define HD_MIN_SCHEDULER_PRIORITY 0x0000u

#define HD_FORCE_OUTPUT 0x4000u

#define HD_CURRENT_BUTTONS 0x2000u
#define HD_CURRENT_POSITION 0x2050u
#define HD_CURRENT_VELOCITY 0x2051u
#define HD_CURRENT_TRANSFORM 0x2052u
#define HD_CURRENT_JOINT_ANGLES 0x2100u
#define HD_CURRENT_GIMBAL_ANGLES 0x2150u
#define HD_CURRENT_FORCE 0x2700u
#define HD_NOMINAL_MAX_FORCE 0x2603u
#define HD_USABLE_WORKSPACE_DIMENSIONS 0x2551u
#define HD_DEVICE_MODEL_TYPE 0x2501u
#define HD_DEVICE_SERIAL_NUMBER 0x2504u

HHD hdInitDevice(HDstring config_name);
void hdDisableDevice(HHD hhd);
void hdEnable(HDenum cap);
void hdDisable(HDenum cap);
void hdStartScheduler(void);
void hdStopScheduler(void);
HDSchedulerHandle hdScheduleAsynchronous(HDSchedulerCallback callback, void* user_data,
                                         HDushort priority);
void hdUnschedule(HDSchedulerHandle handle);
void hdBeginFrame(HHD hhd);
void hdEndFrame(HHD hhd);
void hdGetDoublev(HDenum name, HDdouble* value);
void hdGetIntegerv(HDenum name, HDint* value);
void hdSetDoublev(HDenum name, const HDdouble* value);
HDstring hdGetString(HDenum name);
HDErrorInfo hdGetError(void);
HDstring hdGetErrorString(HDerror code);

#ifdef __cplusplus
}
#endif
