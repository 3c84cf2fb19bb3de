# heldout-rock: the held-out suite expanded to explicit patches (generated from
# vicdata/surfaces/suites/heldout-rock.yaml; a test checks they agree). See eval/README.md.
name: heldout-rock-0
patches:
- length: 0.15246
  friction: 0.35
  offset: 0.01234287796215875
  tilt_deg: 9.197298925937362
- length: 0.14345
  friction: 0.35
  offset: 0.01383669614079015
  tilt_deg: -8.601306856381894
- length: 0.17044
  friction: 0.35
  offset: 0.0014209071801922911
  tilt_deg: -1.0532370108945632
- length: 0.17664
  friction: 0.35
  offset: -0.005114967914163481
  tilt_deg: -3.2202359418180864
- length: 0.19808
  friction: 0.35
  offset: -0.012543466968408464
  tilt_deg: -1.4224717572789625
- length: 0.10447
  friction: 0.7
  offset: -0.012646582764080875
  tilt_deg: 2.5827701846466993
- length: 0.18786
  friction: 0.7
  offset: -0.002407328159827733
  tilt_deg: 4.79727112444177
- length: 0.16389
  friction: 0.7
  offset: -0.002881058505611947
  tilt_deg: -5.822890981661304
- length: 0.11492
  friction: 0.7
  offset: -0.009259515961565963
  tilt_deg: 1.971857334788768
- length: 0.19311
  friction: 0.7
  offset: 0.0018188134189363603
  tilt_deg: 5.384063489894008
- length: 0.12119
  friction: 0.8
  offset: 0.01577093986109239
  tilt_deg: 4.578137151957967
- length: 0.11773
  friction: 0.8
  offset: 0.017975327333138683
  tilt_deg: -2.575381644544902
- length: 0.08114
  friction: 0.8
  offset: 0.016792333935056275
  tilt_deg: 2.067662263486916
- length: 0.08035
  friction: 0.8
  offset: 0.011362663627576822
  tilt_deg: -9.737600239880813
- length: 0.14812
  friction: 0.8
  offset: 0.012943296502577747
  tilt_deg: 6.528209207569654
- length: 0.18277
  friction: 0.8
  offset: 0.014756701624628037
  tilt_deg: -4.169260821086632
- length: 0.15253
  friction: 0.8
  offset: 0.0035623991256689674
  tilt_deg: -3.4012893007603733
- length: 0.10498
  friction: 0.2
  offset: 0.0013117707161573212
  tilt_deg: 2.4894393655639937
- length: 0.10214
  friction: 0.2
  offset: 0.0032086357867403196
  tilt_deg: -0.43215547493771544
- length: 0.15898
  friction: 0.2
  offset: 0.005466189817330807
  tilt_deg: 1.9041786959722826
- length: 0.10276
  friction: 0.2
  offset: 0.002140395819800755
  tilt_deg: -6.626060438902385
- length: 0.13441
  friction: 0.2
  offset: -0.006501594406329675
  tilt_deg: -2.278044305327249
---
name: heldout-rock-1
patches:
- length: 0.08188
  friction: 0.8
  offset: -0.004189404790217241
  tilt_deg: -5.842760017645371
- length: 0.08914
  friction: 0.8
  offset: -0.00843017433010321
  tilt_deg: -0.06603056021681455
- length: 0.09183
  friction: 0.8
  offset: -0.007560800822609556
  tilt_deg: 1.1488042372384
- length: 0.09583
  friction: 0.8
  offset: 0.005059873356323609
  tilt_deg: 13.722027991234903
- length: 0.11042
  friction: 0.8
  offset: 0.020794568702772184
  tilt_deg: 4.179758263667734
- length: 0.12326
  friction: 0.8
  offset: 0.01960786686547333
  tilt_deg: -4.842689562813497
- length: 0.10414
  friction: 0.8
  offset: 0.009208403446650672
  tilt_deg: -5.678999234493685
- length: 0.17407
  friction: 0.8
  offset: 0.008625609413480853
  tilt_deg: 3.022253104217537
- length: 0.1256
  friction: 0.5
  offset: 0.014390945933787315
  tilt_deg: 1.0674468414625684
- length: 0.12448
  friction: 0.5
  offset: 0.003000589874533251
  tilt_deg: -11.409464047660403
- length: 0.12531
  friction: 0.5
  offset: -0.009212460382516031
  tilt_deg: 0.3177130192186497
- length: 0.12298
  friction: 0.5
  offset: -0.017874465804598106
  tilt_deg: -8.335596410439226
- length: 0.11253
  friction: 0.5
  offset: -0.01653257905645099
  tilt_deg: 10.424396431942656
- length: 0.10453
  friction: 0.5
  offset: 0.0023467103627166884
  tilt_deg: 9.267157899795125
- length: 0.13226
  friction: 0.5
  offset: 0.008850460120093455
  tilt_deg: -1.7532538454025388
- length: 0.12723
  friction: 0.35
  offset: 0.005999702863386752
  tilt_deg: -0.7443970147357956
- length: 0.1549
  friction: 0.35
  offset: 0.00927064344444812
  tilt_deg: 3.0284041920106164
- length: 0.09253
  friction: 0.35
  offset: 0.013632709504078234
  tilt_deg: 0.3276610583312367
- length: 0.16115
  friction: 0.35
  offset: 0.011689795475701748
  tilt_deg: -1.569327303783754
- length: 0.16938
  friction: 0.35
  offset: 0.010405246283688285
  tilt_deg: 0.6243811230009012
- length: 0.11086
  friction: 0.5
  offset: 0.009890988697181472
  tilt_deg: -1.485247598101021
- length: 0.14652
  friction: 0.5
  offset: 0.0045706946125342995
  tilt_deg: -3.0340796384554847
- length: 0.15909
  friction: 0.5
  offset: 0.0010913164726650383
  tilt_deg: 0.2907888057832474
- length: 0.14719
  friction: 0.5
  offset: 0.0010425777699790732
  tilt_deg: -0.352241178430659
- length: 0.10285
  friction: 0.5
  offset: -0.00017237939368664888
  tilt_deg: -0.8494934438214176
---
name: heldout-rock-2
patches:
- length: 0.12286
  friction: 0.7
  offset: 0.006742297655972027
  tilt_deg: 6.263472719475482
- length: 0.12046
  friction: 0.7
  offset: 0.018120542145198974
  tilt_deg: 4.401419382684876
- length: 0.09436
  friction: 0.7
  offset: 0.022996274858486265
  tilt_deg: 0.2911954349779659
- length: 0.19146
  friction: 0.7
  offset: 0.020407254817229874
  tilt_deg: -1.6925884231369217
- length: 0.19877
  friction: 0.7
  offset: 0.00988571400571225
  tilt_deg: -4.426061791062907
- length: 0.08034
  friction: 0.7
  offset: -0.002101868823806391
  tilt_deg: -6.102698254688921
- length: 0.09853
  friction: 0.35
  offset: -0.005384310333652711
  tilt_deg: 1.1772749824201676
- length: 0.11993
  friction: 0.35
  offset: -0.004134461144554879
  tilt_deg: 0.22687229054769875
- length: 0.15133
  friction: 0.35
  offset: -0.007471053908389188
  tilt_deg: -2.704355502376279
- length: 0.09605
  friction: 0.35
  offset: 0.0013791410523731965
  tilt_deg: 14.504608202483144
- length: 0.19122
  friction: 0.35
  offset: 0.004511937048118617
  tilt_deg: -5.550606986614139
- length: 0.1162
  friction: 0.35
  offset: -0.0010490006486781334
  tilt_deg: 3.6738161022591242
- length: 0.12168
  friction: 0.35
  offset: 0.0008315586661837666
  tilt_deg: -1.7416331695221803
- length: 0.18414
  friction: 0.7
  offset: -0.000318747638209607
  tilt_deg: 0.4353767987299298
- length: 0.09752
  friction: 0.7
  offset: -0.004679221245777287
  tilt_deg: -5.924703792679091
- length: 0.08216
  friction: 0.7
  offset: -0.00656822398095031
  tilt_deg: 4.414098379913667
- length: 0.13149
  friction: 0.7
  offset: 0.0021236334511271224
  tilt_deg: 4.7999943649008205
- length: 0.10459
  friction: 0.7
  offset: 0.006675126537545888
  tilt_deg: -1.0618277302047363
- length: 0.11882
  friction: 0.7
  offset: 0.0055614180310380405
  tilt_deg: -0.13930553181621685
- length: 0.19779
  friction: 0.35
  offset: 0.007566404770443708
  tilt_deg: 1.2450988372971796
- length: 0.1946
  friction: 0.35
  offset: 0.011842482868680851
  tilt_deg: 1.252090387642121
- length: 0.14278
  friction: 0.35
  offset: 0.009039842112493781
  tilt_deg: -3.9498491593100544
- length: 0.17494
  friction: 0.35
  offset: 0.00012260818095155643
  tilt_deg: -2.6104317969371835
---
name: heldout-rock-3
patches:
- length: 0.1108
  friction: 0.35
  offset: -0.007701614446546486
  tilt_deg: -7.914437597020918
- length: 0.17025
  friction: 0.35
  offset: -0.0015680961856733757
  tilt_deg: 9.231407740924961
- length: 0.1517
  friction: 0.35
  offset: 0.013190377979495887
  tilt_deg: 0.6974417347840427
- length: 0.10604
  friction: 0.35
  offset: 0.008308248393875142
  tilt_deg: -6.248757748184244
- length: 0.18355
  friction: 0.35
  offset: -0.0016678584069164948
  tilt_deg: -2.601967123798567
- length: 0.14427
  friction: 0.35
  offset: -0.0037641745548547653
  tilt_deg: 1.6471479281823405
- length: 0.09313
  friction: 0.2
  offset: -0.009048105591900077
  tilt_deg: -8.97968819218749
- length: 0.0902
  friction: 0.2
  offset: -0.011727868304020303
  tilt_deg: 5.922444339667485
- length: 0.16597
  friction: 0.2
  offset: -0.00500869636316658
  tilt_deg: 1.408676520713134
- length: 0.18797
  friction: 0.2
  offset: 0.0007027828713308884
  tilt_deg: 2.2366784673101283
- length: 0.14226
  friction: 0.2
  offset: -0.0023529501973662157
  tilt_deg: -5.402206430376602
- length: 0.09752
  friction: 0.2
  offset: -0.014125096494734216
  tilt_deg: -5.907861859855446
- length: 0.16457
  friction: 0.5
  offset: -0.015001558076990905
  tilt_deg: 2.9005404389988887
- length: 0.11955
  friction: 0.5
  offset: -0.00534080731945351
  tilt_deg: 5.249090784494431
- length: 0.1977
  friction: 0.5
  offset: -0.005878978160697606
  tilt_deg: -3.4906682040696273
- length: 0.1705
  friction: 0.5
  offset: -0.004765834158801657
  tilt_deg: 4.789499646517097
- length: 0.11065
  friction: 0.5
  offset: 0.01216443424247311
  tilt_deg: 10.032206727935714
- length: 0.19564
  friction: 0.35
  offset: 0.0139334944226318
  tilt_deg: -4.686054749524863
- length: 0.0837
  friction: 0.35
  offset: 0.012112136196769792
  tilt_deg: 8.422870671326598
- length: 0.12851
  friction: 0.35
  offset: 0.012818556077794528
  tilt_deg: -4.883999179538328
- length: 0.14535
  friction: 0.35
  offset: 0.0009012916068642778
  tilt_deg: -5.05359350014823
- length: 0.1501
  friction: 0.35
  offset: 0.0014194372127589866
  tilt_deg: 5.286913427176342
