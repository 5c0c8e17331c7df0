#define MFT_IMPLEMENTATION
#include "/tmp/dbg/mft.h"
#include <stdio.h>
int main(int argc,char**argv){ mft_config c=mft_config_default(); c.n_modules=3; mft_model M; mft_model_init(&M,&c,NULL,0);
 double scale=argc>1?atof(argv[1]):1.0; mft_law_table_s1_circ(&c.circ_default); for(int i=0;i<3;i++) c.circ_default.k[i]*=scale; mft_law_init(&c.circ_default,3,c.circ_default.k,c.circ_default.brk); mft_model_init(&M,&c,NULL,0);
 mft_qs_opts o; memset(&o,0,sizeof o); o.nsteps=40; o.load_start.Fz=1.6; o.load_end.Fz=-0.4;
 /* first go up to 1.6 N to open the circular folds, then down */
 mft_history h; mft_history_alloc(&h,&M,0,200);
 mft_qs_opts u; memset(&u,0,sizeof u); u.nsteps=32; u.load_end.Fz=1.6; mft_quasistatic(&M,&u,&h); printf("up: st=%d count=%d gam0=%.3f\n",h.status,h.count,h.rec[h.count-1].x[9]);
 int nx=h.nx; double x[200]; memcpy(x,h.rec[h.count-1].x,sizeof(double)*nx);
 for(int s=0;s<=50;s++){ mft_load L={0}; L.Fz=1.6-2.0*s/50.0; mft_solve_info inf; int st=mft_newton(&M,&L,x,NULL,&inf,NULL); double g0=x[9],g1=x[10];
   if(s%5==0||st) printf("F=%.3f st=%d it=%d rel=%d res=%.2e gam=%.3f %.3f\n",L.Fz,st,inf.iterations,inf.relaxed,inf.res_norm,g0,g1); if(st) break; }
 return 0;}
