// a header with a deliberate syntax error on line 4
#ifndef BROKEN_H
#define BROKEN_H
inline float broken_fn(float x) { return x +; }
#endif
